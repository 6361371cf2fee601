#include "launch/participant_ports.h"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "runtime/config.h"
#include "dds/rtps_ports.h"

namespace sbw {
namespace {

// True if binding `port` on `address` fails because something holds it.
bool in_use(const std::string& address, int port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;  // cannot tell: let the participant find out
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  ::inet_pton(AF_INET, address.c_str(), &a.sin_addr);
  const bool busy = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 && errno == EADDRINUSE;
  ::close(fd);
  return busy;
}

}  // namespace

void check_participant_ports_free(const Deployment& d, const std::map<std::string, int>& ids, const std::string& host) {
  for (const std::string& process : d.processes()) {
    const ComponentSpec* first = d.members(process).front();
    if (!host.empty() && first->host != host) continue;
    const int id = ids.at(process);
    const std::string address = d.find_host(first->host)->address;
    for (const int port : {static_cast<int>(metatraffic_unicast_port(d.dds.domain_id, id)),
                           static_cast<int>(user_unicast_port(d.dds.domain_id, id))})
      if (in_use(address, port) || in_use("0.0.0.0", port))
        throw ConfigError(fmt::format(
            "DDS domain {}: UDP port {} (of participant id {}, process '{}') is in use by another program - a DDS "
            "participant outside the run? This run's participants take ids 0-{} on this domain; give an outside "
            "tool participant index none (Cyclone: <ParticipantIndex>none</ParticipantIndex>) or {} and up "
            "(docs/interop.md), or use another --domain-id",
            d.dds.domain_id, port, id, process, d.processes().size() - 1, d.processes().size()));
  }
}

}  // namespace sbw
