#pragma once
// Writes rows of doubles as CSV on a background thread, so that formatting
// (the dominant cost of a recorded run) overlaps the simulation instead of
// adding to it. Rows are written in the order they were added: the file is
// the same bytes as a synchronous writer would produce.
//
// Nothing half-written stays: each chunk of whole rows goes out in write()
// calls; at the first error (a full disk) the writer stops, truncates the
// file to the end of the last complete row and reports the error with the
// file and the errno text. Rows added after that are dropped. A kill -9
// mid-write is covered by a RowBoundaryGuard process (row_boundary_guard.h).

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace sbw {

class RowBoundaryGuard;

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
  // True once a write failed (cheap: the recorder asks every step).
  bool failed() const { return failed_.load(std::memory_order_relaxed); }
  std::string error();
  // Complete data rows in the file so far (the header not counted).
  int64_t rows_written();

  // Appends the shortest text that reads back as exactly `v`.
  static void append_number(std::string& out, double v);

 private:
  void hand_over_chunk();
  void worker();

  // Writes all of `text` (whole rows) or records the error and truncates to `good_bytes_`.
  void write_whole(const std::string& text, int64_t rows);

  std::string path_;
  int fd_ = -1;
  int64_t good_bytes_ = 0;  // end of the last complete row on disk
  int64_t rows_written_ = 0;
  std::atomic<bool> failed_{false};
  std::size_t columns_;
  std::vector<double> chunk_;  // rows being filled by the loop thread

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::vector<double>> queue_;
  bool closing_ = false;
  std::string error_;
  std::thread thread_;
  std::unique_ptr<RowBoundaryGuard> guard_;  // cuts a half row if this process is killed
  bool closed_ = false;
};

}  // namespace sbw
