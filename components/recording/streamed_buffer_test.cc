#include "recording/streamed_buffer.h"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <utility>

namespace sbw {
namespace {

// Appends pieces of random sizes (across the staging block's edges) to the
// buffer and to a std::string, and compares the bytes after seal().
void append_random(StreamedBuffer& buffer, std::string& expected, std::mt19937& rng, std::size_t total) {
  std::uniform_int_distribution<std::size_t> size(0, 9000);
  std::uniform_int_distribution<int> byte(0, 255);
  while (expected.size() < total) {
    std::string piece(size(rng), '\0');
    for (char& c : piece) c = static_cast<char>(byte(rng));
    buffer.append(piece.data(), piece.size());
    expected += piece;
    ASSERT_EQ(buffer.size(), expected.size());
  }
}

TEST(StreamedBuffer, HoldsEveryAppendedByteInOrderAfterSeal) {
  std::mt19937 rng(7);
  StreamedBuffer buffer;
  std::string expected;
  append_random(buffer, expected, rng, 300000);
  buffer.seal();
  ASSERT_EQ(buffer.size(), expected.size());
  EXPECT_EQ(std::string(buffer.data(), buffer.size()), expected);

  // Appending after a seal (unaligned now) and sealing again keeps every byte.
  append_random(buffer, expected, rng, 500000);
  buffer.seal();
  EXPECT_EQ(std::string(buffer.data(), buffer.size()), expected);
}

TEST(StreamedBuffer, ClearKeepsTheMemoryAndStartsOverAndAMoveTakesTheBytes) {
  std::mt19937 rng(11);
  StreamedBuffer buffer;
  buffer.reserve(64 * 1024);
  buffer.prefault();
  std::string expected;
  append_random(buffer, expected, rng, 100000);
  buffer.seal();
  const char* memory = buffer.data();
  buffer.clear();
  EXPECT_EQ(buffer.size(), 0u);
  expected.clear();
  append_random(buffer, expected, rng, 50000);  // fits in what the first round grew to
  buffer.seal();
  EXPECT_EQ(buffer.data(), memory);
  EXPECT_EQ(std::string(buffer.data(), buffer.size()), expected);

  StreamedBuffer moved(std::move(buffer));
  EXPECT_EQ(buffer.size(), 0u);
  ASSERT_EQ(moved.size(), expected.size());
  EXPECT_EQ(std::string(moved.data(), moved.size()), expected);
}

}  // namespace
}  // namespace sbw
