#include "recorder/live_server.h"

#define ASIO_STANDALONE
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <nlohmann/json.hpp>

#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace sbw {
namespace {
using WsServer = websocketpp::server<websocketpp::config::asio>;
using Handle = websocketpp::connection_hdl;
constexpr const char* kSubprotocol = "foxglove.websocket.v1";
constexpr int kMaxInFlight = 256;                   // messages handed to the server thread, not yet sent
constexpr std::size_t kMaxBufferedBytes = 4 << 20;  // per client, waiting in its socket buffer
}  // namespace

struct LiveServer::Impl {
  WsServer server;
  std::thread thread;
  std::vector<LiveChannel> channels;
  std::string name;
  // Server thread only: each client's subscriptions, channel id -> subscription id.
  std::map<Handle, std::map<uint32_t, uint32_t>, std::owner_less<Handle>> clients;
  std::atomic<int> in_flight{0};
};

void parse_live_endpoint(const std::string& text, std::string& address, uint16_t& port) {
  const std::size_t colon = text.rfind(':');
  address = colon == std::string::npos ? "127.0.0.1" : text.substr(0, colon);
  const std::string digits = colon == std::string::npos ? text : text.substr(colon + 1);
  char* end = nullptr;
  const long p = std::strtol(digits.c_str(), &end, 10);
  if (digits.empty() || *end != '\0' || p < 0 || p > 65535 || address.empty())
    throw std::invalid_argument("'" + text + "': must be PORT or ADDRESS:PORT, PORT in [0, 65535]");
  port = static_cast<uint16_t>(p);
}

LiveServer::LiveServer(const std::string& address, uint16_t port, std::string name, std::vector<LiveChannel> channels)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.channels = std::move(channels);
  m.name = std::move(name);
  WsServer& s = m.server;
  s.clear_access_channels(websocketpp::log::alevel::all);
  s.clear_error_channels(websocketpp::log::elevel::all);
  s.init_asio();
  s.set_reuse_addr(true);
  // Only clients that speak the protocol (Foxglove asks for it by name).
  s.set_validate_handler([&s](Handle h) {
    auto con = s.get_con_from_hdl(h);
    for (const std::string& p : con->get_requested_subprotocols())
      if (p == kSubprotocol) {
        con->select_subprotocol(kSubprotocol);
        return true;
      }
    return false;
  });
  s.set_open_handler([this, &m, &s](Handle h) {
    m.clients[h];
    nlohmann::json info = {{"op", "serverInfo"},
                           {"name", m.name},
                           {"capabilities", nlohmann::json::array()},
                           {"metadata", nlohmann::json::object()}};
    nlohmann::json advertise = {{"op", "advertise"}, {"channels", nlohmann::json::array()}};
    for (const LiveChannel& c : m.channels)
      advertise["channels"].push_back({{"id", c.id},
                                       {"topic", c.topic},
                                       {"encoding", c.encoding},
                                       {"schemaName", c.schema_name},
                                       {"schema", c.schema},
                                       {"schemaEncoding", c.schema_encoding}});
    websocketpp::lib::error_code ec;
    s.send(h, info.dump(), websocketpp::frame::opcode::text, ec);
    s.send(h, advertise.dump(), websocketpp::frame::opcode::text, ec);
    (void)this;
  });
  s.set_close_handler([this, &m](Handle h) {
    auto it = m.clients.find(h);
    if (it == m.clients.end()) return;
    subscribers_ -= static_cast<int>(it->second.size());
    m.clients.erase(it);
  });
  s.set_message_handler([this, &m](Handle h, WsServer::message_ptr msg) {
    if (msg->get_opcode() != websocketpp::frame::opcode::text) return;  // no client publishing
    const nlohmann::json j = nlohmann::json::parse(msg->get_payload(), nullptr, false);
    if (!j.is_object() || !j.contains("op")) return;
    auto& subs = m.clients[h];
    const std::string op = j.value("op", "");
    if (op == "subscribe" && j.contains("subscriptions") && j["subscriptions"].is_array()) {
      for (const auto& sub : j["subscriptions"])
        if (sub.contains("id") && sub.contains("channelId") && !subs.count(sub["channelId"].get<uint32_t>())) {
          subs[sub["channelId"].get<uint32_t>()] = sub["id"].get<uint32_t>();
          ++subscribers_;
        }
    } else if (op == "unsubscribe" && j.contains("subscriptionIds") && j["subscriptionIds"].is_array()) {
      for (const auto& id : j["subscriptionIds"])
        for (auto it = subs.begin(); it != subs.end(); ++it)
          if (it->second == id.get<uint32_t>()) {
            subs.erase(it);
            --subscribers_;
            break;
          }
    }
  });
  websocketpp::lib::error_code ec;
  s.listen(asio::ip::tcp::endpoint(asio::ip::make_address(address, ec), port), ec);
  if (ec)
    throw std::runtime_error("live view: cannot listen on " + address + ":" + std::to_string(port) + ": " +
                             ec.message());
  s.start_accept(ec);
  if (ec) throw std::runtime_error("live view: " + ec.message());
  port_ = s.get_local_endpoint(ec).port();
  m.thread = std::thread([&s] { s.run(); });
}

LiveServer::~LiveServer() {
  Impl& m = *impl_;
  asio::post(m.server.get_io_service(), [&m] {
    websocketpp::lib::error_code ec;
    m.server.stop_listening(ec);
    for (auto& [h, subs] : m.clients) m.server.close(h, websocketpp::close::status::going_away, "run ended", ec);
  });
  // The closes finish (or time out), then run() returns.
  std::thread stopper([&m] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    m.server.stop();
  });
  m.thread.join();
  stopper.join();
}

void LiveServer::publish(uint32_t channel, uint64_t timestamp_ns, const void* data, std::size_t size) {
  Impl& m = *impl_;
  if (m.in_flight.load(std::memory_order_relaxed) >= kMaxInFlight) {
    ++dropped_;
    return;
  }
  ++m.in_flight;
  // The frame: opcode 0x01, uint32 subscription id (filled per client), uint64 timestamp, payload.
  auto frame = std::make_shared<std::string>(1 + 4 + 8 + size, '\0');
  (*frame)[0] = 0x01;
  std::memcpy(frame->data() + 5, &timestamp_ns, 8);
  std::memcpy(frame->data() + 13, data, size);
  asio::post(m.server.get_io_service(), [this, &m, channel, frame] {
    for (auto& [h, subs] : m.clients) {
      auto it = subs.find(channel);
      if (it == subs.end()) continue;
      websocketpp::lib::error_code ec;
      auto con = m.server.get_con_from_hdl(h, ec);
      if (ec || con->get_buffered_amount() > kMaxBufferedBytes) {  // a slow client: drop, do not pile up
        ++dropped_;
        continue;
      }
      std::memcpy(frame->data() + 1, &it->second, 4);
      m.server.send(h, frame->data(), frame->size(), websocketpp::frame::opcode::binary, ec);
      if (!ec) ++sent_;
    }
    --m.in_flight;
  });
}

}  // namespace sbw
