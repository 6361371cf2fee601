#pragma once
// Writes rows of doubles as CSV on a background thread, so that formatting
// (the dominant cost of a recorded run) overlaps the simulation instead of
// adding to it. Rows are written in the order they were added: the file is
// the same bytes as a synchronous writer would produce.

#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace sbw {

class CsvWriter {
 public:
  // Creates (truncates) `path` and writes `header` (one line, no newline). Throws on failure.
  CsvWriter(const std::string& path, const std::string& header, std::size_t columns);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  // Copies one row of `columns` values.
  void add_row(const double* values);
  // Writes every row added so far, closes the file. Idempotent. Returns "" or the I/O error.
  std::string close();

  // Appends the shortest text that reads back as exactly `v`.
  static void append_number(std::string& out, double v);

 private:
  void hand_over_chunk();
  void worker();

  std::FILE* file_ = nullptr;
  std::size_t columns_;
  std::vector<double> chunk_;  // rows being filled by the loop thread

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::vector<double>> queue_;
  bool closing_ = false;
  std::string error_;
  std::thread thread_;
  bool closed_ = false;
};

}  // namespace sbw
