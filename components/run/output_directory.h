#pragma once
// The output directory of a run: at start, the result files of an earlier
// run are removed and a RUNNING marker is written, so an old summary.json
// never sits beside a new recording; the marker goes when the summary is
// written. A directory with RUNNING in it holds a run in progress, or one
// that was killed (its recording ends at a complete row, it has no summary).
// The summary's space is set aside at the start (runtime/atomic_file.h,
// ReservedFile): a disk that fills up during the run still gets the summary
// that names the file it filled with.

#include <memory>
#include <string>

#include "run/run_files.h"
#include "runtime/atomic_file.h"

namespace sbw {

class OutputDirectory {
 public:
  // Creates `dir` if needed; throws FileWriteError if it cannot be written.
  OutputDirectory(const std::string& dir, const std::string& what);
  // Writes summary.json (complete or absent; throws FileWriteError) and removes the marker.
  void write_summary(const std::string& json);

 private:
  std::string dir_;
  std::unique_ptr<ReservedFile> summary_;
};

}  // namespace sbw
