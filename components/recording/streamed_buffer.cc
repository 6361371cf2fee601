#include "recording/streamed_buffer.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <cstdlib>
#include <cstring>
#include <new>
#include <utility>

namespace sbw {
namespace {

constexpr std::size_t kLine = 64;

char* allocate(std::size_t bytes) {
  void* p = std::aligned_alloc(kLine, (bytes + kLine - 1) / kLine * kLine);
  if (p == nullptr) throw std::bad_alloc();
  return static_cast<char*>(p);
}

}  // namespace

void StreamedBuffer::Free::operator()(char* p) const { std::free(p); }

StreamedBuffer::StreamedBuffer(StreamedBuffer&& other) noexcept { *this = std::move(other); }

StreamedBuffer& StreamedBuffer::operator=(StreamedBuffer&& other) noexcept {
  data_ = std::move(other.data_);
  stage_ = std::move(other.stage_);
  capacity_ = std::exchange(other.capacity_, 0);
  sealed_ = std::exchange(other.sealed_, 0);
  staged_ = std::exchange(other.staged_, 0);
  return *this;
}

void StreamedBuffer::reserve(std::size_t bytes) {
  if (bytes <= capacity_) return;
  const std::size_t capacity = (bytes + kBlock - 1) / kBlock * kBlock;
  std::unique_ptr<char[], Free> bigger(allocate(capacity));
  if (sealed_ > 0) std::memcpy(bigger.get(), data_.get(), sealed_);
  data_ = std::move(bigger);
  capacity_ = capacity;
}

void StreamedBuffer::prefault() {
  if (capacity_ > 0) std::memset(data_.get(), 0, capacity_);
  if (!stage_) stage_.reset(allocate(kBlock));
}

void StreamedBuffer::grow(std::size_t at_least) {
  std::size_t capacity = capacity_ == 0 ? kBlock * 16 : capacity_;
  while (capacity < at_least) capacity *= 2;
  reserve(capacity);
}

void StreamedBuffer::append(const void* bytes, std::size_t n) {
  if (!stage_) stage_.reset(allocate(kBlock));
  const char* from = static_cast<const char*>(bytes);
  while (n > 0) {
    const std::size_t piece = std::min(n, kBlock - staged_);
    std::memcpy(stage_.get() + staged_, from, piece);
    staged_ += piece;
    from += piece;
    n -= piece;
    if (staged_ == kBlock) flush_block();
  }
}

void StreamedBuffer::flush_block() {
  if (sealed_ + kBlock > capacity_) grow(sealed_ + kBlock);
#if defined(__SSE2__)
  // Aligned unless appended to after a seal() (then plain stores below).
  if (sealed_ % sizeof(__m128i) == 0) {
    auto* to = reinterpret_cast<__m128i*>(data_.get() + sealed_);
    const auto* from = reinterpret_cast<const __m128i*>(stage_.get());
    for (std::size_t i = 0; i < kBlock / sizeof(__m128i); ++i) _mm_stream_si128(to + i, _mm_load_si128(from + i));
    sealed_ += kBlock;
    staged_ = 0;
    return;
  }
#endif
  std::memcpy(data_.get() + sealed_, stage_.get(), kBlock);
  sealed_ += kBlock;
  staged_ = 0;
}

void StreamedBuffer::seal() {
  if (staged_ > 0) {
    if (sealed_ + staged_ > capacity_) grow(sealed_ + staged_);
    std::memcpy(data_.get() + sealed_, stage_.get(), staged_);
    sealed_ += staged_;
    staged_ = 0;
  }
#if defined(__SSE2__)
  _mm_sfence();  // the streamed stores are weakly ordered: done before the hand-over
#endif
}

void StreamedBuffer::clear() {
  sealed_ = 0;
  staged_ = 0;
}

}  // namespace sbw
