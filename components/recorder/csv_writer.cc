#include "recorder/csv_writer.h"

#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace sbw {
namespace {
constexpr std::size_t kRowsPerChunk = 1024;
}

CsvWriter::CsvWriter(const std::string& path, const std::string& header, std::size_t columns) : columns_(columns) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw std::runtime_error("cannot create '" + path + "': " + std::strerror(errno));
  std::fputs(header.c_str(), file_);
  std::fputc('\n', file_);
  chunk_.reserve(kRowsPerChunk * columns_);
  thread_ = std::thread([this] { worker(); });
}

CsvWriter::~CsvWriter() { close(); }

void CsvWriter::add_row(const double* values) {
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
    if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (error_.empty()) error_ = std::string("write failed: ") + std::strerror(errno);
    }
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
  if (std::fclose(file_) != 0 && error_.empty()) error_ = std::string("close failed: ") + std::strerror(errno);
  file_ = nullptr;
  return error_;
}

}  // namespace sbw
