#pragma once
// A live view of a running loop for Foxglove: a WebSocket server speaking
// the Foxglove WebSocket protocol v1 (subprotocol foxglove.websocket.v1;
// github.com/foxglove/ws-protocol docs/spec.md). On connection it sends
// serverInfo and one advertise with every channel (topic, encoding cdr or
// json, the schema: IDL text, encoding omgidl); a client subscribes to
// channels and gets Message Data frames (opcode 0x01, subscription id,
// timestamp, the message bytes).
//
// The loop never waits for it: publish() hands the bytes to the server's
// own thread (asio) and returns; when clients cannot keep up, messages are
// dropped (counted), not queued without bound. Clients are served only what
// arrives after they subscribed; nothing is replayed.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace sbw {

struct LiveChannel {
  uint32_t id = 0;
  std::string topic;
  std::string encoding;         // "cdr" | "json"
  std::string schema_name;      // "sbw::msg::Measurement"
  std::string schema;           // the IDL text (omgidl) or a JSON schema
  std::string schema_encoding;  // "omgidl" | "jsonschema"
};

class LiveServer {
 public:
  // Listens on `address`:`port` ("127.0.0.1", 8765); port 0 picks a free one.
  // Throws std::runtime_error naming the address if it cannot listen.
  LiveServer(const std::string& address, uint16_t port, std::string name, std::vector<LiveChannel> channels);
  ~LiveServer();
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;

  uint16_t port() const { return port_; }
  // Any client subscribed to anything? (cheap: the loop asks before encoding)
  bool has_subscribers() const { return subscribers_.load(std::memory_order_relaxed) > 0; }
  // Sends one message of `channel` to its subscribers (from any thread).
  void publish(uint32_t channel, uint64_t timestamp_ns, const void* data, std::size_t size);
  int64_t dropped() const { return dropped_.load(); }
  int64_t sent() const { return sent_.load(); }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  uint16_t port_ = 0;
  std::atomic<int> subscribers_{0};
  std::atomic<int64_t> dropped_{0};
  std::atomic<int64_t> sent_{0};
};

// "PORT" or "ADDRESS:PORT" (default address 127.0.0.1: a live view is not
// offered to the network unless asked). Throws std::invalid_argument.
void parse_live_endpoint(const std::string& text, std::string& address, uint16_t& port);

}  // namespace sbw
