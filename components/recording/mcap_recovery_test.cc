// The MCAP reader on cut and corrupt files, and recovery of a cut file into
// a complete one (the end-to-end check with @mcap/core is tests/mcap/).
#include "recording/mcap_recovery.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "recording/mcap_reader.h"
#include "recording/mcap_writer.h"

namespace sbw {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("sbw_recovery_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_all(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

struct Message {
  uint16_t channel;
  uint32_t sequence;
  uint64_t log_time;
  std::string data;
  bool operator==(const Message& o) const {
    return channel == o.channel && sequence == o.sequence && log_time == o.log_time && data == o.data;
  }
};

std::vector<Message> messages_of(const std::string& path, std::map<uint16_t, McapChannelInfo>& channels) {
  std::vector<Message> out;
  read_mcap(path, channels, [&](const McapMessageView& m) {
    out.push_back({m.channel, m.sequence, m.log_time, std::string(m.data, m.size)});
  });
  return out;
}

// A recording of `steps` steps, two channels, in small chunks; the bytes of
// the complete file.
std::string write_recording(const std::string& path, int steps) {
  McapWriter w(path, McapWriter::Compression::kZstd, true, 4096);
  const uint16_t schema = w.add_schema("sbw::msg::Measurement", "omgidl", "module sbw { };");
  const uint16_t a = w.add_channel(schema, "measurement", "cdr", {{"producer", "sensor"}});
  const uint16_t b = w.add_channel(0, "faults", "json");
  for (int k = 0; k < steps; ++k) {
    const std::string payload = "step " + std::to_string(k) + std::string(40, static_cast<char>('a' + k % 26));
    w.add_message(a, static_cast<uint32_t>(k), 1'000'000ull * k, 0, payload.data(), payload.size());
    w.add_message(b, static_cast<uint32_t>(k), 1'000'000ull * k, 0, "{}", 2);
    w.boundary();
  }
  EXPECT_EQ(w.close(), "");
  return read_all(path);
}

TEST(McapRecovery, ACutFileIsWrittenAgainWithEveryWholeRecordAndItsChannels) {
  const std::string whole = temp_path("whole.mcap"), cut = temp_path("cut.mcap"), out = temp_path("out.mcap");
  const std::string bytes = write_recording(whole, 2000);
  std::map<uint16_t, McapChannelInfo> whole_channels;
  const std::vector<Message> all = messages_of(whole, whole_channels);
  ASSERT_EQ(all.size(), 4000u);

  // Cut inside a record in the middle of the data section.
  write_all(cut, bytes.substr(0, bytes.size() / 2));
  std::map<uint16_t, McapChannelInfo> ignored;
  EXPECT_THROW(messages_of(cut, ignored), std::runtime_error) << "a strict reader reports the partial record";

  const McapRecovery r = recover_mcap(cut, out);
  EXPECT_FALSE(r.was_complete);
  EXPECT_TRUE(r.dropped_partial_record);
  EXPECT_EQ(r.compression, "zstd");
  EXPECT_TRUE(r.indexed);
  EXPECT_EQ(r.channels, 2);
  EXPECT_GT(r.messages, 1000u);
  EXPECT_LT(r.messages, 4000u);

  // The recovered file reads strictly, to its end, and holds a prefix of the
  // messages, whole steps only, with the same channels, schemas included.
  std::map<uint16_t, McapChannelInfo> channels;
  const std::vector<Message> got = messages_of(out, channels);
  ASSERT_EQ(got.size(), r.messages);
  EXPECT_EQ(got.size() % 2, 0u) << "a step's two messages stay together";
  EXPECT_TRUE(std::equal(got.begin(), got.end(), all.begin()));
  ASSERT_EQ(channels.size(), 2u);
  EXPECT_EQ(channels[1].topic, "measurement");
  EXPECT_EQ(channels[1].metadata, (std::map<std::string, std::string>{{"producer", "sensor"}}));
  EXPECT_EQ(channels[1].schema_name, "sbw::msg::Measurement");
  EXPECT_EQ(channels[1].schema_data, "module sbw { };");
  EXPECT_EQ(channels[2].schema_id, 0);

  // A complete file is left alone.
  EXPECT_TRUE(recover_mcap(out, out).was_complete);
  EXPECT_TRUE(recover_mcap(whole, temp_path("unused.mcap")).was_complete);
  EXPECT_FALSE(std::filesystem::exists(temp_path("unused.mcap")));
  for (const std::string& f : {whole, cut, out}) std::filesystem::remove(f);
}

// A length field past the end of the file (a corrupt or cut record header)
// is not allocated: the strict reader names the record, the tolerant one stops.
TEST(McapRecovery, ARecordLongerThanTheFileIsNotAllocated) {
  const std::string path = temp_path("huge.mcap");
  std::string bytes = write_recording(path, 10);
  const std::size_t keep = bytes.size() / 2;
  std::string corrupt(bytes.data(), 8);  // the magic
  const uint8_t op = 0x06;
  const uint64_t length = uint64_t{1} << 60;
  corrupt.append(reinterpret_cast<const char*>(&op), 1);
  corrupt.append(reinterpret_cast<const char*>(&length), 8);
  corrupt.append(bytes.data() + 8, keep - 8);
  write_all(path, corrupt);
  std::map<uint16_t, McapChannelInfo> channels;
  try {
    messages_of(path, channels);
    ADD_FAILURE() << "no error for a record of 2^60 bytes";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("record at byte 8: record cut short"), std::string::npos) << e.what();
  }
  const McapChunkLayout layout = probe_chunk_layout(path);  // found by fuzzing: it resized to the claimed length
  EXPECT_FALSE(layout.chunked);
  McapStream tolerant(path, channels, true);
  McapMessageView m;
  EXPECT_FALSE(tolerant.next(m));
  EXPECT_TRUE(tolerant.cut_tail());
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace sbw
