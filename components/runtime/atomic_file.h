#pragma once
// Result files that are complete or absent: written to a temporary file in
// the same directory, checked, fsync'd, renamed over the target and the
// directory fsync'd. A full disk or a kill never leaves half a summary.json,
// and never replaces a good file with an empty one.

#include <cstddef>
#include <stdexcept>
#include <string>

namespace sbw {

// A result file could not be written: names the file and the errno text.
class FileWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws FileWriteError (the temporary file removed) on any failure.
void write_file_atomically(const std::string& path, const std::string& content);

// The second half of it, for a temporary file written by other means (a
// recovered MCAP file): syncs `tmp`, renames it over `path`, syncs the
// directory. Throws FileWriteError (`tmp` removed) on failure.
void commit_file(const std::string& tmp, const std::string& path);

// A result file whose space is set aside at the start of a run (fallocate
// of PATH.reserve): written at the end into those blocks, it needs no new
// ones, so a disk that filled up meanwhile - with the recording, or a
// process's log - does not also lose the summary that says so. Where the
// space cannot be set aside, or the content outgrows it, write() is
// write_file_atomically(). The reserve is removed when written or destroyed;
// a killed process leaves it (OutputDirectory removes it at the next start).
class ReservedFile {
 public:
  ReservedFile(std::string path, std::size_t bytes);
  ~ReservedFile();
  ReservedFile(const ReservedFile&) = delete;
  ReservedFile& operator=(const ReservedFile&) = delete;
  // Complete or absent, as write_file_atomically; throws FileWriteError.
  void write(const std::string& content);
  static std::string reserve_of(const std::string& path) { return path + ".reserve"; }

 private:
  std::string path_, reserve_;
  std::size_t bytes_ = 0;
  int fd_ = -1;
};

}  // namespace sbw
