#include "recording/csv_writer.h"

#include "recording/row_boundary_guard.h"

#include <fcntl.h>
#include <unistd.h>

#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace sbw {
namespace {
constexpr std::size_t kRowsPerChunk = 1024;

std::string fmt_rows(int64_t rows) { return " (the file keeps its first " + std::to_string(rows) + " complete rows)"; }
}  // namespace

CsvWriter::CsvWriter(const std::string& path, const std::string& header, std::size_t columns)
    : path_(path), columns_(columns) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot create '" + path + "': " + std::strerror(errno));
  write_whole(header + "\n", 0);
  if (failed()) {
    ::close(fd_);
    throw std::runtime_error(error_);
  }
  try {
    guard_ = std::make_unique<RowBoundaryGuard>(fd_);
  } catch (...) {
    ::close(fd_);
    throw;
  }
  chunk_.reserve(kRowsPerChunk * columns_);
  thread_ = std::thread([this] { worker(); });
}

CsvWriter::~CsvWriter() { close(); }

void CsvWriter::write_whole(const std::string& text, int64_t rows) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int e = n == 0 ? ENOSPC : errno;
      // Back to the end of the last complete row: a reader never sees half a row.
      const bool truncated = ::ftruncate(fd_, good_bytes_) == 0 && ::lseek(fd_, good_bytes_, SEEK_SET) >= 0;
      std::lock_guard<std::mutex> lock(mutex_);
      if (error_.empty())
        error_ = std::string("cannot write ") + path_ + ": " + std::strerror(e) +
                 (truncated ? fmt_rows(rows_written_) : std::string(" (and truncating it failed)"));
      failed_.store(true);
      return;
    }
    done += static_cast<std::size_t>(n);
  }
  good_bytes_ += static_cast<int64_t>(text.size());
  std::lock_guard<std::mutex> lock(mutex_);
  rows_written_ += rows;
}

std::string CsvWriter::error() {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

int64_t CsvWriter::rows_written() {
  std::lock_guard<std::mutex> lock(mutex_);
  return rows_written_;
}

void CsvWriter::add_row(const double* values) {
  if (failed()) return;
  chunk_.insert(chunk_.end(), values, values + columns_);
  if (chunk_.size() >= kRowsPerChunk * columns_) hand_over_chunk();
}

void CsvWriter::hand_over_chunk() {
  if (chunk_.empty()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.push_back(std::move(chunk_));
  }
  wake_.notify_one();
  chunk_ = std::vector<double>();
  chunk_.reserve(kRowsPerChunk * columns_);
}

void CsvWriter::append_number(std::string& out, double v) {
  if (v == 0.0 && !std::signbit(v)) {  // many columns are unused zeros
    out += '0';
    return;
  }
  char text[32];
  const auto result = std::to_chars(text, text + sizeof text, v);
  out.append(text, result.ptr);
}

void CsvWriter::worker() {
  std::string text;
  for (;;) {
    std::vector<double> chunk;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return closing_ || !queue_.empty(); });
      if (queue_.empty()) return;  // closing and drained
      chunk = std::move(queue_.front());
      queue_.pop_front();
    }
    text.clear();
    for (std::size_t i = 0; i < chunk.size(); i += columns_) {
      for (std::size_t c = 0; c < columns_; ++c) {
        if (c > 0) text += ',';
        append_number(text, chunk[i + c]);
      }
      text += '\n';
    }
    if (!failed()) write_whole(text, static_cast<int64_t>(chunk.size() / columns_));
  }
}

std::string CsvWriter::close() {
  if (closed_) return error_;
  closed_ = true;
  hand_over_chunk();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
  }
  wake_.notify_one();
  thread_.join();
  guard_->release();  // every write is done: the file ends at a row
  // No fsync: a kill or a full disk must not cut a row, which the writes
  // ensure; durability across a power loss is not asked of a recording.
  if (::close(fd_) != 0 && error_.empty()) error_ = std::string("cannot close ") + path_ + ": " + std::strerror(errno);
  fd_ = -1;
  return error_;
}

}  // namespace sbw
