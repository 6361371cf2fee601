#include "recording/mcap_writer.h"

#include "recording/row_boundary_guard.h"

#include <fcntl.h>
#include <lz4frame.h>
#include <unistd.h>
#include <zlib.h>
#include <zstd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace sbw {
namespace {

constexpr char kMagic[] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};
// A chunk ends at the first step boundary past chunk_bytes: room for one more step.
constexpr std::size_t kChunkSlack = 64 * 1024;
constexpr std::size_t kSpareChunks = 3;
constexpr int kZstdLevel = 1;  // the fastest: recording must keep pace with the loop

// Little-endian fields (MCAP's byte order; the hosts we build for are little-endian too).
void put_u8(std::string& out, uint8_t v) { out.push_back(static_cast<char>(v)); }
void put_u16(std::string& out, uint16_t v) { out.append(reinterpret_cast<const char*>(&v), 2); }
void put_u32(std::string& out, uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); }
void put_u64(std::string& out, uint64_t v) { out.append(reinterpret_cast<const char*>(&v), 8); }
void put_string(std::string& out, const std::string& s) {
  put_u32(out, static_cast<uint32_t>(s.size()));
  out += s;
}
// <opcode><uint64 length><content>
void put_record(std::string& out, uint8_t op, const std::string& content) {
  put_u8(out, op);
  put_u64(out, content.size());
  out += content;
}
uint32_t crc32_of(const char* bytes, std::size_t size, uint32_t crc = 0) {
  return static_cast<uint32_t>(::crc32(crc, reinterpret_cast<const Bytef*>(bytes), static_cast<uInt>(size)));
}
uint32_t crc32_of(const std::string& bytes, uint32_t crc = 0) { return crc32_of(bytes.data(), bytes.size(), crc); }
const char* compression_name(McapWriter::Compression c) {
  switch (c) {
    case McapWriter::Compression::kZstd:
      return "zstd";
    case McapWriter::Compression::kLz4:
      return "lz4";
    case McapWriter::Compression::kNone:
      break;
  }
  return "";
}

// Compresses `in` into `out` (its capacity reused from chunk to chunk).
void compress_into(McapWriter::Compression c, const StreamedBuffer& in, std::string& out) {
  if (c == McapWriter::Compression::kZstd) {
    out.resize(ZSTD_compressBound(in.size()));
    const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), kZstdLevel);
    if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
    out.resize(n);
  } else {
    LZ4F_preferences_t prefs;
    std::memset(&prefs, 0, sizeof prefs);
    prefs.frameInfo.contentSize = in.size();
    out.resize(LZ4F_compressFrameBound(in.size(), &prefs));
    const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), &prefs);
    if (LZ4F_isError(n)) throw std::runtime_error(std::string("lz4: ") + LZ4F_getErrorName(n));
    out.resize(n);
  }
}

}  // namespace

McapWriter::Compression McapWriter::compression_of(const std::string& name) {
  if (name == "none") return Compression::kNone;
  if (name == "zstd") return Compression::kZstd;
  if (name == "lz4") return Compression::kLz4;
  throw std::invalid_argument("unknown compression '" + name + "' (none, zstd, lz4)");
}

McapWriter::McapWriter(const std::string& path, Compression compression, bool indexed, std::size_t chunk_bytes)
    : path_(path), compression_(compression), indexed_(indexed), chunk_bytes_(chunk_bytes) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot create '" + path + "': " + std::strerror(errno));
  std::string start(kMagic, sizeof kMagic);
  std::string header;
  put_string(header, "");     // profile: none of the well-known ones (our types are plain OMG IDL + CDR)
  put_string(header, "sbw");  // library
  put_record(start, kHeader, header);
  if (!write_out(start)) {
    ::close(fd_);
    throw std::runtime_error(error_);
  }
  good_bytes_ = file_bytes_;
  try {
    guard_ = std::make_unique<RowBoundaryGuard>(fd_);
  } catch (...) {
    ::close(fd_);
    throw;
  }
  guard_->commit(good_bytes_);
  thread_ = std::thread([this] { worker(); });
}

McapWriter::~McapWriter() { close(); }

uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  if (declared_) throw std::logic_error("MCAP schema added after the first message");
  const uint16_t id = ++schema_count_;
  std::string s;
  put_u16(s, id);
  put_string(s, name);
  put_string(s, encoding);
  put_string(s, data);  // uint32 length-prefixed bytes: the same layout as a string
  put_record(schemas_, kSchema, s);
  return id;
}

uint16_t McapWriter::add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                 const std::map<std::string, std::string>& metadata) {
  if (declared_) throw std::logic_error("MCAP channel added after the first message");
  const uint16_t id = ++channel_count_;
  std::string c;
  put_u16(c, id);
  put_u16(c, schema_id);
  put_string(c, topic);
  put_string(c, message_encoding);
  std::string map;
  for (const auto& [k, v] : metadata) {
    put_string(map, k);
    put_string(map, v);
  }
  put_string(c, map);
  put_record(channels_, kChannel, c);
  channel_messages_.resize(id + 1, 0);
  return id;
}

// Schemas and channels go into the data section once, ahead of every chunk.
void McapWriter::write_declarations() {
  declared_ = true;
  std::lock_guard<std::mutex> lock(mutex_);
  queue_.push_back(PendingChunk{});
  const std::string declarations = schemas_ + channels_;  // a marker: written as is, not as a chunk
  queue_.back().records.append(declarations.data(), declarations.size());
  queue_.back().records.seal();
  queue_.back().messages = UINT64_MAX;
  wake_.notify_one();
  take_spare_chunk_locked();
}

// The next chunk to fill: one the worker has emptied (or prepared), if one is
// back - its buffers keep their memory and their pages (a fresh MiB costs the
// loop thread 256 page faults) - else a new one.
void McapWriter::take_spare_chunk_locked() {
  if (!spare_chunks_.empty()) {
    chunk_ = std::move(spare_chunks_.back());
    spare_chunks_.pop_back();
  }
  chunk_.records.reserve(chunk_bytes_ + kChunkSlack);
}

void McapWriter::add_message(uint16_t channel, uint32_t sequence, uint64_t log_time, uint64_t publish_time,
                             const void* data, std::size_t size) {
  if (!declared_) write_declarations();
  if (chunk_.messages == 0) chunk_.start_time = log_time;
  chunk_.start_time = std::min(chunk_.start_time, log_time);
  chunk_.end_time = std::max(chunk_.end_time, log_time);
  // The record header in one piece: <0x05><uint64 length><channel><sequence><log_time><publish_time>.
  constexpr std::size_t kHead = 1 + 8 + 2 + 4 + 8 + 8;
  char head[kHead];
  const uint64_t length = 2 + 4 + 8 + 8 + size;
  head[0] = static_cast<char>(kMessage);
  std::memcpy(head + 1, &length, 8);
  std::memcpy(head + 9, &channel, 2);
  std::memcpy(head + 11, &sequence, 4);
  std::memcpy(head + 15, &log_time, 8);
  std::memcpy(head + 23, &publish_time, 8);
  chunk_.records.append(head, kHead);
  chunk_.records.append(static_cast<const char*>(data), size);
  ++chunk_.messages;
  ++channel_messages_[channel];
  if (message_count_ == 0) first_time_ = log_time;
  first_time_ = std::min(first_time_, log_time);
  last_time_ = std::max(last_time_, log_time);
  ++message_count_;
}

void McapWriter::boundary() {
  if (chunk_.records.size() >= chunk_bytes_) hand_over_chunk();
}

void McapWriter::hand_over_chunk() {
  if (chunk_.messages == 0) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    chunk_.records.seal();
    queue_.push_back(std::move(chunk_));
  }
  wake_.notify_one();
  chunk_ = PendingChunk{};
  std::lock_guard<std::mutex> lock(mutex_);
  take_spare_chunk_locked();
}

bool McapWriter::write_out(const char* bytes, std::size_t size) {
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd_, bytes + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      fail(n == 0 ? ENOSPC : errno);
      return false;
    }
    done += static_cast<std::size_t>(n);
    file_bytes_ += static_cast<uint64_t>(n);
  }
  return true;
}

void McapWriter::fail(int error_number) {
  // Back to the end of the last complete chunk: a reader never meets half a record.
  const bool cut = ::ftruncate(fd_, static_cast<off_t>(good_bytes_)) == 0;
  std::lock_guard<std::mutex> lock(mutex_);
  if (error_.empty())
    error_ = std::string("cannot write ") + path_ + ": " + std::strerror(error_number) +
             (cut ? " (the file keeps its first " + std::to_string(messages_written_) +
                        " messages, in complete chunks, without a summary: `sbw recover " + path_ + "` adds it)"
                  : std::string(" (and truncating it failed)"));
  failed_ = true;
}

// The message index of a chunk, from its records (on the writer's thread:
// the loop only appends bytes): <0x05><uint64 length><uint16 channel><uint32
// sequence><uint64 log_time>... per message.
void McapWriter::index_messages(const StreamedBuffer& records) {
  for (auto& entries : message_index_) entries.clear();
  const char* data = records.data();
  for (std::size_t at = 0; at + 9 <= records.size();) {
    uint64_t length;
    std::memcpy(&length, data + at + 1, 8);
    if (static_cast<uint8_t>(data[at]) == kMessage) {
      uint16_t channel;
      uint64_t log_time;
      std::memcpy(&channel, data + at + 9, 2);
      std::memcpy(&log_time, data + at + 15, 8);
      if (channel >= message_index_.size()) message_index_.resize(channel + 1);
      message_index_[channel].emplace_back(log_time, at);
    }
    at += 9 + length;
  }
}

void McapWriter::write_chunk(PendingChunk& chunk) {
  if (chunk.messages == UINT64_MAX) {  // the declarations
    if (write_out(chunk.records.data(), chunk.records.size())) good_bytes_ = file_bytes_;
    guard_->commit(good_bytes_);
    return;
  }
  // The compressed records, or the records themselves: no copy of a chunk
  // is made on its way out (each would touch a fresh MiB of memory).
  const char* payload = chunk.records.data();
  std::size_t payload_size = chunk.records.size();
  try {
    if (compression_ != Compression::kNone) {
      compress_into(compression_, chunk.records, compressed_);
      payload = compressed_.data();
      payload_size = compressed_.size();
    }
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (error_.empty()) error_ = "cannot write " + path_ + ": " + e.what();
    failed_ = true;
    return;
  }
  const std::string compression = compression_name(compression_);
  std::string head;
  put_u8(head, kChunk);
  put_u64(head, 8 + 8 + 8 + 4 + 4 + compression.size() + 8 + payload_size);
  put_u64(head, chunk.start_time);
  put_u64(head, chunk.end_time);
  put_u64(head, chunk.records.size());
  put_u32(head, crc32_of(chunk.records.data(), chunk.records.size()));
  put_string(head, compression);
  put_u64(head, payload_size);
  const uint64_t chunk_length = head.size() + payload_size;
  ChunkIndexEntry entry{chunk.start_time, chunk.end_time,      file_bytes_, chunk_length, {}, 0,
                        payload_size,     chunk.records.size()};
  if (indexed_) index_messages(chunk.records);
  std::string out;  // the message indexes
  for (uint16_t channel = 0; indexed_ && channel < message_index_.size(); ++channel) {
    const auto& entries = message_index_[channel];
    if (entries.empty()) continue;
    std::string m;
    put_u16(m, channel);
    put_u32(m, static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [time, offset] : entries) {
      put_u64(m, time);
      put_u64(m, offset);
    }
    entry.index_offsets[channel] = file_bytes_ + chunk_length + out.size();
    const std::size_t before = out.size();
    put_record(out, kMessageIndex, m);
    entry.index_length += out.size() - before;
  }
  if (!write_out(head) || !write_out(payload, payload_size)) return;
  if (!write_out(out)) return;
  good_bytes_ = file_bytes_;
  guard_->commit(good_bytes_);
  ++chunk_count_;
  if (indexed_) chunk_index_.push_back(entry);
  std::lock_guard<std::mutex> lock(mutex_);
  messages_written_ += chunk.messages;
  last_time_written_ = std::max<int64_t>(last_time_written_, static_cast<int64_t>(chunk.end_time));
}

void McapWriter::worker() {
  // The loop thread's next chunk buffers, their pages touched here: a fresh
  // MiB costs the thread that first writes it 256 page faults.
  for (std::size_t i = 0; i < kSpareChunks; ++i) {
    PendingChunk spare;
    spare.records.reserve(chunk_bytes_ + kChunkSlack);
    spare.records.prefault();
    std::lock_guard<std::mutex> lock(mutex_);
    spare_chunks_.push_back(std::move(spare));
  }
  for (;;) {
    PendingChunk chunk;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return closing_ || !queue_.empty(); });
      if (queue_.empty()) return;  // closing and drained
      chunk = std::move(queue_.front());
      queue_.pop_front();
      if (failed_) continue;
    }
    write_chunk(chunk);
    chunk.records.clear();
    chunk.start_time = chunk.end_time = 0;
    chunk.messages = 0;
    std::lock_guard<std::mutex> lock(mutex_);
    if (spare_chunks_.size() < kSpareChunks) spare_chunks_.push_back(std::move(chunk));
  }
}

// DataEnd, then the summary section grouped by opcode, the summary offsets and the footer.
std::string McapWriter::summary_and_footer() {
  std::string out;
  std::string data_end;
  put_u32(data_end, 0);  // no data-section CRC (the chunks carry their own)
  put_record(out, kDataEnd, data_end);

  const uint64_t summary_start = file_bytes_ + out.size();
  std::string summary;
  std::string offsets;
  auto group = [&](uint8_t op, const std::string& records) {
    if (records.empty()) return;
    std::string o;
    put_u8(o, op);
    put_u64(o, summary_start + summary.size());
    put_u64(o, records.size());
    put_record(offsets, kSummaryOffset, o);
    summary += records;
  };
  group(kSchema, schemas_);
  group(kChannel, channels_);
  std::string indexes;
  for (const ChunkIndexEntry& e : chunk_index_) {
    std::string r;
    put_u64(r, e.start_time);
    put_u64(r, e.end_time);
    put_u64(r, e.offset);
    put_u64(r, e.length);
    std::string map;
    for (const auto& [channel, offset] : e.index_offsets) {
      put_u16(map, channel);
      put_u64(map, offset);
    }
    put_string(r, map);
    put_u64(r, e.index_length);
    put_string(r, compression_name(compression_));
    put_u64(r, e.compressed_size);
    put_u64(r, e.uncompressed_size);
    put_record(indexes, kChunkIndex, r);
  }
  group(kChunkIndex, indexes);
  std::string stats;
  put_u64(stats, message_count_);
  put_u16(stats, schema_count_);
  put_u32(stats, channel_count_);
  put_u32(stats, 0);  // attachments
  put_u32(stats, 0);  // metadata
  put_u32(stats, chunk_count_);
  put_u64(stats, message_count_ > 0 ? first_time_ : 0);
  put_u64(stats, message_count_ > 0 ? last_time_ : 0);
  std::string counts;
  for (uint16_t channel = 1; channel < channel_messages_.size(); ++channel) {
    put_u16(counts, channel);
    put_u64(counts, channel_messages_[channel]);
  }
  put_string(stats, counts);
  std::string stats_record;
  put_record(stats_record, kStatistics, stats);
  group(kStatistics, stats_record);

  const uint64_t offsets_start = summary_start + summary.size();
  // Footer: summary_start, summary_offset_start, then the CRC of everything
  // from the summary's first byte through summary_offset_start.
  std::string footer_head;
  put_u8(footer_head, kFooter);
  put_u64(footer_head, 8 + 8 + 4);
  put_u64(footer_head, summary.empty() ? 0 : summary_start);
  put_u64(footer_head, offsets.empty() ? 0 : offsets_start);
  const uint32_t crc = crc32_of(footer_head, crc32_of(offsets, crc32_of(summary)));
  out += summary;
  out += offsets;
  out += footer_head;
  put_u32(out, crc);
  out.append(kMagic, sizeof kMagic);
  return out;
}

std::string McapWriter::close() {
  if (closed_) return error();
  closed_ = true;
  if (!declared_) write_declarations();
  hand_over_chunk();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
  }
  wake_.notify_one();
  thread_.join();
  if (!failed_ && write_out(summary_and_footer())) guard_->release();  // complete: leave it as it is
  if (::close(fd_) != 0 && error_.empty()) error_ = std::string("cannot close ") + path_ + ": " + std::strerror(errno);
  fd_ = -1;
  return error_;
}

bool McapWriter::failed() { return failed_.load(); }

std::string McapWriter::error() {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

int64_t McapWriter::last_time_written() {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_time_written_;
}

uint64_t McapWriter::messages_written() {
  std::lock_guard<std::mutex> lock(mutex_);
  return messages_written_;
}

}  // namespace sbw
