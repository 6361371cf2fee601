#pragma once
// Result files that are complete or absent: written to a temporary file in
// the same directory, checked, fsync'd, renamed over the target and the
// directory fsync'd. A full disk or a kill never leaves half a summary.json,
// and never replaces a good file with an empty one.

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

}  // namespace sbw
