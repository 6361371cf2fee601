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

struct Reader {
  std::map<uint16_t, McapChannelInfo>& channels;
  std::map<uint16_t, std::pair<std::string, std::string>> schemas;  // id -> (name, encoding)
  const std::function<void(const McapMessageView&)>& on_message;
  std::string path;
  uint64_t messages = 0;

  // Records in `c` until its end; false once the data section has ended.
  bool records(Cursor& c, uint64_t base) {
    while (!c.done()) {
      const uint64_t at = base + c.at();
      const uint8_t op = c.get<uint8_t>();
      const uint64_t length = c.get<uint64_t>();
      Cursor r(c.take(length), length, path + ": record at byte " + std::to_string(at));
      switch (op) {
        case 0x03: {  // Schema
          const uint16_t id = r.get<uint16_t>();
          std::string name = r.string();
          std::string encoding = r.string();
          schemas[id] = {std::move(name), std::move(encoding)};
          break;
        }
        case 0x04: {  // Channel
          McapChannelInfo ch;
          ch.id = r.get<uint16_t>();
          const uint16_t schema = r.get<uint16_t>();
          ch.topic = r.string();
          ch.message_encoding = r.string();
          if (auto it = schemas.find(schema); it != schemas.end()) {
            ch.schema_name = it->second.first;
            ch.schema_encoding = it->second.second;
          }
          channels[ch.id] = ch;
          break;
        }
        case 0x05: {  // Message
          McapMessageView m;
          m.channel = r.get<uint16_t>();
          m.sequence = r.get<uint32_t>();
          m.log_time = r.get<uint64_t>();
          m.publish_time = r.get<uint64_t>();
          m.size = length - (2 + 4 + 8 + 8);
          m.data = r.take(m.size);
          ++messages;
          on_message(m);
          break;
        }
        case 0x06: {  // Chunk
          r.get<uint64_t>();  // start time
          r.get<uint64_t>();  // end time
          const uint64_t uncompressed = r.get<uint64_t>();
          const uint32_t crc = r.get<uint32_t>();
          const std::string compression = r.string();
          const uint64_t size = r.get<uint64_t>();
          const std::string what = path + ": chunk at byte " + std::to_string(at);
          const std::string data = decompress(compression, r.take(size), size, uncompressed, what);
          if (crc != 0 &&
              crc != static_cast<uint32_t>(::crc32(0, reinterpret_cast<const Bytef*>(data.data()),
                                                   static_cast<uInt>(data.size()))))
            throw std::runtime_error(what + ": CRC mismatch");
          Cursor inner(data.data(), data.size(), what);
          records(inner, 0);
          break;
        }
        case 0x0F:  // Data End: the summary follows
          return false;
        default:  // header, indexes, attachments, metadata: not needed to read messages
          break;
      }
    }
    return true;
  }
};

}  // namespace

uint64_t read_mcap(const std::string& path, std::map<uint16_t, McapChannelInfo>& channels,
                   const std::function<void(const McapMessageView&)>& on_message) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open '" + path + "'");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string bytes = buffer.str();
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw std::runtime_error(path + ": not an MCAP file (no magic)");
  Reader reader{channels, {}, on_message, path};
  Cursor c(bytes.data() + sizeof kMagic, bytes.size() - sizeof kMagic, path);
  reader.records(c, sizeof kMagic);
  return reader.messages;
}

}  // namespace sbw
