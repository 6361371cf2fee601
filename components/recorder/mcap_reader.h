#pragma once
// Reads the messages of an MCAP file (the ones McapWriter writes, and any
// other file of major version 0): records in the data section, in file
// order, chunks decompressed (zstd, lz4, none) and their CRCs checked. It
// reads sequentially and ignores the summary, so a file cut back to its
// last complete chunk (a full disk, a killed run) reads up to there.

#include <cstdint>
#include <functional>
#include <map>
#include <string>

namespace sbw {

struct McapChannelInfo {
  uint16_t id = 0;
  std::string topic;
  std::string message_encoding;
  std::string schema_name;
  std::string schema_encoding;
};

struct McapMessageView {
  uint16_t channel = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;
  uint64_t publish_time = 0;
  const char* data = nullptr;
  std::size_t size = 0;
};

// Calls on_message for every message in file order; `channels` holds every
// channel seen before that message. Throws std::runtime_error naming the
// file and the byte offset of a malformed record. Returns the message count.
uint64_t read_mcap(const std::string& path, std::map<uint16_t, McapChannelInfo>& channels,
                   const std::function<void(const McapMessageView&)>& on_message);

}  // namespace sbw
