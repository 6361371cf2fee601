#pragma once
// The output directory of a run: at start, the result files of an earlier
// run are removed and a RUNNING marker is written, so an old summary.json
// never sits beside a new recording; the marker goes when the summary is
// written. A directory with RUNNING in it holds a run in progress, or one
// that was killed (its recording ends at a complete row, it has no summary).

#include <string>

namespace sbw {

inline constexpr const char* kRunningMarker = "RUNNING";

class OutputDirectory {
 public:
  // Creates `dir` if needed; throws FileWriteError if it cannot be written.
  OutputDirectory(const std::string& dir, const std::string& what);
  // The summary is written: remove the marker.
  void complete();

 private:
  std::string dir_;
};

}  // namespace sbw
