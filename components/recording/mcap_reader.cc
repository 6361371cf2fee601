#include "recording/mcap_reader.h"

#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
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

// The most a chunk may claim to hold uncompressed. Ours are 1 MiB (64 KiB
// for process logs); others' are a few MiB. A corrupt or hostile size field
// must not become an allocation.
constexpr uint64_t kMaxChunkBytes = uint64_t{1} << 28;

std::string decompress(const std::string& compression, const char* data, std::size_t size, uint64_t uncompressed,
                       const std::string& what) {
  if (uncompressed > kMaxChunkBytes)
    throw std::runtime_error(what + ": the chunk claims " + std::to_string(uncompressed) +
                             " bytes uncompressed, more than the 256 MiB this reader accepts");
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

McapStream::McapStream(const std::string& path, std::map<uint16_t, McapChannelInfo>& channels, bool tolerate_cut_tail)
    : path_(path), channels_(channels), in_(path, std::ios::binary), tolerate_cut_tail_(tolerate_cut_tail) {
  if (!in_) throw std::runtime_error("cannot open '" + path + "'");
  char magic[sizeof kMagic];
  if (!in_.read(magic, sizeof magic) || std::memcmp(magic, kMagic, sizeof kMagic) != 0)
    throw std::runtime_error(path + ": not an MCAP file (no magic)");
  offset_ = sizeof kMagic;
  std::error_code error;
  file_size_ = std::filesystem::file_size(path, error);
  if (error) throw std::runtime_error("cannot read the size of '" + path + "': " + error.message());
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
    char head[9] = {};
    in_.read(head, sizeof head);
    if (in_.gcount() == 0) return false;  // the file ends between records (cut back, or no summary)
    const std::string what = path_ + ": record at byte " + std::to_string(offset_);
    uint8_t op = 0;
    uint64_t length = 0;
    std::memcpy(&op, head, 1);
    std::memcpy(&length, head + 1, 8);
    // A length past the end of the file is a cut (or a corrupt) record: never allocated.
    auto fits = [&] { return length <= file_size_ - std::min(file_size_, offset_ + sizeof head); };
    bool whole = in_.gcount() == sizeof head;
    if (whole && !fits()) {
      std::error_code error;  // the file may have grown since it was opened
      file_size_ = std::filesystem::file_size(path_, error);
      whole = fits();
    }
    if (whole) {
      body_.resize(length);
      whole = length == 0 || in_.read(body_.data(), static_cast<std::streamsize>(length));
    }
    if (!whole) {  // the file ends inside this record
      if (!tolerate_cut_tail_) throw std::runtime_error(what + ": record cut short");
      cut_tail_ = true;
      return false;
    }
    offset_ += sizeof head + length;
    Cursor r(body_.data(), body_.size(), what);
    if (op == 0x0F) {  // Data End: the summary follows
      ended_ = true;
      return false;
    }
    if (op == 0x06) {     // Chunk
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
      Schema schema;
      schema.name = r.string();
      schema.encoding = r.string();
      schema.data = r.string();  // uint32 length-prefixed bytes: a string's layout
      schemas_[id] = std::move(schema);
      return false;
    }
    case 0x04: {  // Channel
      McapChannelInfo ch;
      ch.id = r.get<uint16_t>();
      ch.schema_id = r.get<uint16_t>();
      ch.topic = r.string();
      ch.message_encoding = r.string();
      const std::string map = r.string();  // uint32 byte length, then key/value strings
      for (Cursor m(map.data(), map.size(), what); !m.done();) {
        std::string key = m.string();
        ch.metadata[std::move(key)] = m.string();
      }
      if (auto it = schemas_.find(ch.schema_id); it != schemas_.end()) {
        ch.schema_name = it->second.name;
        ch.schema_encoding = it->second.encoding;
        ch.schema_data = it->second.data;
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

bool mcap_file_is_complete(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in || in.tellg() < static_cast<std::streamoff>(2 * sizeof kMagic)) return false;
  char tail[sizeof kMagic];
  in.seekg(-static_cast<std::streamoff>(sizeof kMagic), std::ios::end);
  return in.read(tail, sizeof tail) && std::memcmp(tail, kMagic, sizeof kMagic) == 0;
}

McapChunkLayout probe_chunk_layout(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[sizeof kMagic];
  if (!in.read(magic, sizeof magic) || std::memcmp(magic, kMagic, sizeof kMagic) != 0)
    throw std::runtime_error(path + ": not an MCAP file (no magic)");
  std::error_code error;
  const uint64_t file_size = std::filesystem::file_size(path, error);
  McapChunkLayout layout;
  char head[9];
  for (uint64_t at = sizeof kMagic; in.read(head, sizeof head); at += sizeof head) {
    const uint8_t op = static_cast<uint8_t>(head[0]);
    uint64_t length;
    std::memcpy(&length, head + 1, 8);
    if (layout.chunked) {  // the record after the first chunk
      layout.message_indexes = op == 0x07;
      break;
    }
    if (error || length > file_size - std::min(file_size, at + sizeof head)) break;  // cut or corrupt: no more layout
    at += length;
    if (op == 0x0F) break;  // Data End before any chunk
    if (op != 0x06) {
      in.seekg(static_cast<std::streamoff>(length), std::ios::cur);
      continue;
    }
    // Chunk: start, end, uncompressed size (uint64 each), CRC (uint32), then the compression string.
    char fixed[8 + 8 + 8 + 4 + 4];
    if (length < sizeof fixed || !in.read(fixed, sizeof fixed)) break;
    uint32_t name_length;
    std::memcpy(&name_length, fixed + 28, 4);
    if (name_length > length - sizeof fixed || name_length > 64) break;  // "zstd", "lz4", ""
    layout.compression.resize(name_length);
    if (!in.read(layout.compression.data(), name_length)) break;
    layout.chunked = true;
    in.seekg(static_cast<std::streamoff>(length - sizeof fixed - name_length), std::ios::cur);
  }
  return layout;
}

uint64_t read_mcap(const std::string& path, std::map<uint16_t, McapChannelInfo>& channels,
                   const std::function<void(const McapMessageView&)>& on_message) {
  McapStream stream(path, channels);
  McapMessageView m;
  while (stream.next(m)) on_message(m);
  return stream.messages();
}

}  // namespace sbw
