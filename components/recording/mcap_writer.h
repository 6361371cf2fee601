#pragma once
// Writes an MCAP file (https://mcap.dev/spec, major version 0): a header,
// the schemas and channels, messages in chunks (optionally zstd or lz4
// compressed) each followed by its message indexes, and a summary section -
// schemas, channels, chunk indexes, statistics, summary offsets - with a CRC,
// so indexed readers (Foxglove, @mcap/core, the mcap CLI) seek by time.
//
// Chunks are compressed, indexed and written on a background thread, as the
// CSV writer formats on one: the loop only appends message bytes, through a
// StreamedBuffer (non-temporal stores: the chunk's memory was last read on the
// writer's core), and the writer's thread builds the message indexes from the
// records themselves. At the first
// write error (a full disk) the writer stops, cuts the file back to the end
// of the last complete chunk and its indexes, and reports the error with the
// file and the errno text; a file cut like this has no summary, and a stream
// reader reads every message up to there. A SIGKILL leaves the same: a
// RowBoundaryGuard process cuts the file back to the last complete chunk.
// `sbw recover` (recording/mcap_recovery.h) writes such a file again with its summary.
//
// All schemas and channels are declared before the first message.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "recording/streamed_buffer.h"

namespace sbw {

class RowBoundaryGuard;

class McapWriter {
 public:
  enum class Compression { kNone, kZstd, kLz4 };
  // "none" | "zstd" | "lz4"; throws std::invalid_argument otherwise.
  static Compression compression_of(const std::string& name);

  // Creates (truncates) `path` and writes the magic and the header record.
  // Throws std::runtime_error naming the file on failure.
  // indexed: message indexes after each chunk and chunk indexes in the
  // summary, so indexed readers (Foxglove's, @mcap/core's McapIndexedReader)
  // seek by time; 16 bytes per message. Without them readers stream the file.
  McapWriter(const std::string& path, Compression compression, bool indexed = true, std::size_t chunk_bytes = 1 << 20);
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Ids from 1 in call order.
  uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  uint16_t add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                       const std::map<std::string, std::string>& metadata = {});

  // One message; log_time and publish_time in ns.
  void add_message(uint16_t channel, uint32_t sequence, uint64_t log_time, uint64_t publish_time, const void* data,
                   std::size_t size);
  // A chunk may end here (and only here): the messages of one step stay in
  // one chunk, so a file cut back to its last chunk holds whole steps.
  void boundary();

  // Writes the last chunk, the summary and the footer; closes. Idempotent.
  // Returns "" or the I/O error.
  std::string close();
  bool failed();
  std::string error();
  uint64_t messages_written();  // messages in complete chunks on disk
  // The latest log_time in complete chunks on disk, or -1 if none.
  int64_t last_time_written();

 private:
  struct PendingChunk {
    StreamedBuffer records;  // uncompressed
    uint64_t start_time = 0, end_time = 0;
    uint64_t messages = 0;
  };
  struct ChunkIndexEntry {
    uint64_t start_time, end_time, offset, length;
    std::map<uint16_t, uint64_t> index_offsets;
    uint64_t index_length, compressed_size, uncompressed_size;
  };

  void write_declarations();
  void hand_over_chunk();
  void take_spare_chunk_locked();  // mutex_ held
  void worker();
  void write_chunk(PendingChunk& chunk);
  void index_messages(const StreamedBuffer& records);
  // Appends `bytes` to the file; false (and the error recorded) on failure.
  bool write_out(const std::string& bytes) { return write_out(bytes.data(), bytes.size()); }
  bool write_out(const char* bytes, std::size_t size);
  void fail(int error_number);
  std::string summary_and_footer();

  std::string path_;
  Compression compression_;
  bool indexed_;
  std::size_t chunk_bytes_;
  int fd_ = -1;
  uint64_t file_bytes_ = 0;  // written so far (the offset of the next byte)
  uint64_t good_bytes_ = 0;  // end of the last complete chunk and its indexes

  std::string schemas_, channels_;  // their records, for the data and the summary sections
  uint16_t schema_count_ = 0, channel_count_ = 0;
  bool declared_ = false;

  PendingChunk chunk_;                      // being filled by the loop thread
  std::vector<uint64_t> channel_messages_;  // [channel id]
  uint64_t message_count_ = 0, first_time_ = 0, last_time_ = 0;

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<PendingChunk> queue_;
  std::vector<PendingChunk> spare_chunks_;  // written out, emptied, their memory kept for reuse
  std::string compressed_;                  // worker thread only
  std::vector<std::vector<std::pair<uint64_t, uint64_t>>>
      message_index_;  // worker thread only: [channel id] -> (log_time, offset)
  bool closing_ = false;
  std::atomic<bool> failed_{false};  // set under mutex_ (with error_), read without it: the loop asks every step
  std::string error_;
  uint64_t messages_written_ = 0;
  int64_t last_time_written_ = -1;
  std::vector<ChunkIndexEntry> chunk_index_;  // worker thread only
  uint32_t chunk_count_ = 0;                  // worker thread only
  std::unique_ptr<RowBoundaryGuard> guard_;   // told each complete chunk's end
  std::thread thread_;
  bool closed_ = false;
};

}  // namespace sbw
