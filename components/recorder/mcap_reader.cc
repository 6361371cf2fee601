#include "recorder/mcap_reader.h"

#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace sbw {
namespace {

constexpr char kMagic[] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};

// A bounds-checked little-endian cursor over one buffer.
class Cursor {
 public:
  Cursor(const char* data, std::size_t size, std::string what) : data_(data), size_(size), what_(std::move(what)) {}
  bool done() const { return at_ >= size_; }
  std::size_t at() const { return at_; }
  template <class T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, data_ + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  std::string string() {
    const uint32_t n = get<uint32_t>();
    need(n);
    std::string s(data_ + at_, n);
    at_ += n;
    return s;
  }
  const char* take(std::size_t n) {
    need(n);
    const char* p = data_ + at_;
    at_ += n;
    return p;
  }

 private:
  void need(std::size_t n) const {
    if (n > size_ - at_) throw std::runtime_error(what_ + ": record cut short at byte " + std::to_string(at_));
  }
  const char* data_;
  std::size_t size_;
  std::size_t at_ = 0;
  std::string what_;
};

std::string decompress(const std::string& compression, const char* data, std::size_t size, uint64_t uncompressed,
                       const std::string& what) {
  std::string out(uncompressed, '\0');
  if (compression.empty()) {
    if (size != uncompressed) throw std::runtime_error(what + ": uncompressed chunk of the wrong size");
    std::memcpy(out.data(), data, size);
  } else if (compression == "zstd") {
    const std::size_t n = ZSTD_decompress(out.data(), out.size(), data, size);
    if (ZSTD_isError(n) || n != uncompressed) throw std::runtime_error(what + ": bad zstd chunk");
  } else if (compression == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)))
      throw std::runtime_error(what + ": lz4 context");
    std::size_t dst = out.size(), src = size;
    const std::size_t r = LZ4F_decompress(ctx, out.data(), &dst, data, &src, nullptr);
    LZ4F_freeDecompressionContext(ctx);
    if (LZ4F_isError(r) || dst != uncompressed) throw std::runtime_error(what + ": bad lz4 chunk");
  } else {
    throw std::runtime_error(what + ": unknown chunk compression '" + compression + "'");
  }
  return out;
}

}  // namespace

McapStream::McapStream(const std::string& path, std::map<uint16_t, McapChannelInfo>& channels)
    : path_(path), channels_(channels), in_(path, std::ios::binary) {
  if (!in_) throw std::runtime_error("cannot open '" + path + "'");
  char magic[sizeof kMagic];
  if (!in_.read(magic, sizeof magic) || std::memcmp(magic, kMagic, sizeof kMagic) != 0)
    throw std::runtime_error(path + ": not an MCAP file (no magic)");
  offset_ = sizeof kMagic;
}

McapStream::~McapStream() = default;

bool McapStream::next(McapMessageView& m) {
  for (;;) {
    if (chunk_at_ < chunk_.size()) {  // the records of the current chunk first
      Cursor c(chunk_.data() + chunk_at_, chunk_.size() - chunk_at_, chunk_what_);
      const uint8_t op = c.get<uint8_t>();
      const uint64_t length = c.get<uint64_t>();
      const char* body = c.take(length);
      chunk_at_ += c.at();
      if (record(op, body, length, m, chunk_what_)) return true;
      continue;
    }
    if (ended_) return false;
    // The next record of the data section: <opcode><uint64 length><body>.
    char head[9];
    in_.read(head, sizeof head);
    if (in_.gcount() == 0) return false;  // the file ends between records (cut back, or no summary)
    const std::string what = path_ + ": record at byte " + std::to_string(offset_);
    if (in_.gcount() != sizeof head) throw std::runtime_error(what + ": record cut short");
    uint8_t op;
    uint64_t length;
    std::memcpy(&op, head, 1);
    std::memcpy(&length, head + 1, 8);
    body_.resize(length);
    if (length > 0 && !in_.read(body_.data(), static_cast<std::streamsize>(length)))
      throw std::runtime_error(what + ": record cut short");
    offset_ += sizeof head + length;
    Cursor r(body_.data(), body_.size(), what);
    if (op == 0x0F) {  // Data End: the summary follows
      ended_ = true;
      return false;
    }
    if (op == 0x06) {  // Chunk
      r.get<uint64_t>();  // start time
      r.get<uint64_t>();  // end time
      const uint64_t uncompressed = r.get<uint64_t>();
      const uint32_t crc = r.get<uint32_t>();
      const std::string compression = r.string();
      const uint64_t size = r.get<uint64_t>();
      chunk_what_ = path_ + ": chunk at byte " + std::to_string(offset_ - sizeof head - length);
      chunk_ = decompress(compression, r.take(size), size, uncompressed, chunk_what_);
      chunk_at_ = 0;
      if (crc != 0 && crc != static_cast<uint32_t>(::crc32(0, reinterpret_cast<const Bytef*>(chunk_.data()),
                                                           static_cast<uInt>(chunk_.size()))))
        throw std::runtime_error(chunk_what_ + ": CRC mismatch");
      continue;
    }
    if (record(op, body_.data(), length, m, what)) return true;
  }
}

// A record outside a chunk's framing: schemas and channels are kept, a
// message is returned (true); the rest is not needed to read messages.
bool McapStream::record(uint8_t op, const char* body, uint64_t length, McapMessageView& m, const std::string& what) {
  Cursor r(body, length, what);
  switch (op) {
    case 0x03: {  // Schema
      const uint16_t id = r.get<uint16_t>();
      std::string name = r.string();
      std::string encoding = r.string();
      schemas_[id] = {std::move(name), std::move(encoding)};
      return false;
    }
    case 0x04: {  // Channel
      McapChannelInfo ch;
      ch.id = r.get<uint16_t>();
      const uint16_t schema = r.get<uint16_t>();
      ch.topic = r.string();
      ch.message_encoding = r.string();
      if (auto it = schemas_.find(schema); it != schemas_.end()) {
        ch.schema_name = it->second.first;
        ch.schema_encoding = it->second.second;
      }
      channels_[ch.id] = ch;
      return false;
    }
    case 0x05: {  // Message
      m.channel = r.get<uint16_t>();
      m.sequence = r.get<uint32_t>();
      m.log_time = r.get<uint64_t>();
      m.publish_time = r.get<uint64_t>();
      m.size = length - (2 + 4 + 8 + 8);
      m.data = r.take(m.size);
      ++messages_;
      return true;
    }
    default:  // header, indexes, attachments, metadata
      return false;
  }
}

uint64_t read_mcap(const std::string& path, std::map<uint16_t, McapChannelInfo>& channels,
                   const std::function<void(const McapMessageView&)>& on_message) {
  McapStream stream(path, channels);
  McapMessageView m;
  while (stream.next(m)) on_message(m);
  return stream.messages();
}

}  // namespace sbw
