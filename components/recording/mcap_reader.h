#pragma once
// Reads the messages of an MCAP file (the ones McapWriter writes, and any
// other file of major version 0): records in the data section, in file
// order, chunks decompressed (zstd, lz4, none) and their CRCs checked. It
// reads sequentially and ignores the summary, so a file cut back to its
// last complete chunk (a full disk, a killed run) reads up to there.

#include <cstdint>
#include <fstream>
#include <functional>
#include <map>
#include <string>

namespace sbw {

struct McapChannelInfo {
  uint16_t id = 0;
  std::string topic;
  std::string message_encoding;
  std::map<std::string, std::string> metadata;
  uint16_t schema_id = 0;  // 0: no schema
  std::string schema_name;
  std::string schema_encoding;
  std::string schema_data;  // the schema's text (our IDL), as in the file
};

struct McapMessageView {
  uint16_t channel = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;
  uint64_t publish_time = 0;
  const char* data = nullptr;
  std::size_t size = 0;
};

// The messages of one file, pulled one at a time: it reads the file
// sequentially and holds one record or chunk at a time, so a file larger
// than memory (the logs of a long run, launch/output_log.h) reads in bounded
// memory. `channels` gets every channel seen so far. Throws
// std::runtime_error naming the file and the byte offset of a malformed record.
class McapStream {
 public:
  // tolerate_cut_tail: a top-level record cut short by the end of the file
  // ends the stream (cut_tail() says so) instead of throwing - for reading
  // whatever a file cut anywhere holds whole.
  McapStream(const std::string& path, std::map<uint16_t, McapChannelInfo>& channels, bool tolerate_cut_tail = false);
  ~McapStream();
  McapStream(const McapStream&) = delete;
  McapStream& operator=(const McapStream&) = delete;
  // The next message; false at the end of the data section or of the file.
  // The view is valid until the next call.
  bool next(McapMessageView& m);
  uint64_t messages() const { return messages_; }
  // Whether the data section ended (a complete file; a cut one just stops).
  bool reached_data_end() const { return ended_; }
  bool cut_tail() const { return cut_tail_; }

 private:
  bool record(uint8_t op, const char* body, uint64_t length, McapMessageView& m, const std::string& what);

  std::string path_;
  std::map<uint16_t, McapChannelInfo>& channels_;
  struct Schema {
    std::string name, encoding, data;
  };
  std::map<uint16_t, Schema> schemas_;
  std::ifstream in_;
  uint64_t offset_ = 0;  // of the next top-level record
  uint64_t file_size_ = 0;
  std::string body_;          // the current top-level record
  std::string chunk_;         // the current chunk, decompressed
  std::size_t chunk_at_ = 0;  // its next record
  std::string chunk_what_;
  uint64_t messages_ = 0;
  bool ended_ = false;  // Data End seen
  bool tolerate_cut_tail_ = false;
  bool cut_tail_ = false;  // a partial record at the end, not read
};

// A complete MCAP file ends with the magic it starts with (after its
// footer); one cut short by a full disk or a kill does not.
bool mcap_file_is_complete(const std::string& path);

// How a file's first chunk was written: its compression ("" for none) and
// whether message indexes follow it. Reads record headers only. chunked is
// false for a file without a chunk.
struct McapChunkLayout {
  bool chunked = false;
  std::string compression;
  bool message_indexes = false;
};
McapChunkLayout probe_chunk_layout(const std::string& path);

// Calls on_message for every message in file order; `channels` holds every
// channel seen before that message. Throws std::runtime_error naming the
// file and the byte offset of a malformed record. Returns the message count.
uint64_t read_mcap(const std::string& path, std::map<uint16_t, McapChannelInfo>& channels,
                   const std::function<void(const McapMessageView&)>& on_message);

}  // namespace sbw
