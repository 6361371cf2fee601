#pragma once
// A growable byte buffer that one thread fills and another thread reads
// afterwards (an MCAP chunk: the loop appends its records, the writer's
// thread compresses them). Appends go to a small staging block that stays
// in the filling core's cache; each full block is copied into the buffer
// with non-temporal stores, which write whole cache lines to memory without
// first fetching them. Why: the buffer is recycled, so its lines were last
// read on the writer's core, and ordinary stores would pull each one back
// across cores before overwriting it (measured in docs/recordings.md).
//
// seal() makes every appended byte visible in data(); call it before the
// buffer is handed to another thread (the hand-over's mutex then orders it).

#include <cstddef>
#include <memory>

namespace sbw {

class StreamedBuffer {
 public:
  StreamedBuffer() = default;
  StreamedBuffer(StreamedBuffer&& other) noexcept;
  StreamedBuffer& operator=(StreamedBuffer&& other) noexcept;
  StreamedBuffer(const StreamedBuffer&) = delete;
  StreamedBuffer& operator=(const StreamedBuffer&) = delete;

  void reserve(std::size_t bytes);
  // Touches every reserved page, so that filling the buffer later takes no
  // page fault (call it on a thread other than the one that will fill it).
  void prefault();
  void append(const void* bytes, std::size_t n);
  void seal();
  void clear();                                           // keeps the memory
  std::size_t size() const { return sealed_ + staged_; }  // appended so far
  const char* data() const { return data_.get(); }        // valid up to size() after seal()

 private:
  static constexpr std::size_t kBlock = 4096;
  struct Free {
    void operator()(char* p) const;
  };
  void flush_block();  // the full staging block into the buffer, streamed
  void grow(std::size_t at_least);

  std::unique_ptr<char[], Free> data_;
  std::size_t capacity_ = 0;
  std::size_t sealed_ = 0;  // bytes in data_
  std::size_t staged_ = 0;  // bytes in stage_
  std::unique_ptr<char[], Free> stage_;
};

}  // namespace sbw
