#pragma once
// RTPS well-known ports (DDSI-RTPS 2.x, 9.6.1.1) with the default port
// parameters (PB 7400, DG 250, PG 2, d1 10, d3 11): every port of domain d
// lies in 7400 + 250 d + [0, 250). The DDS bindings announce peers at their
// metatraffic port, the launcher checks that its participants' ports are
// free, and the shared-memory clean-up removes the files named after them.

#include <cstdint>

namespace sbw {

constexpr int64_t kRtpsPortsPerDomain = 250;

constexpr int64_t rtps_first_port(int64_t domain) { return 7400 + kRtpsPortsPerDomain * domain; }

// Unicast discovery (metatraffic) and user data of a participant.
constexpr uint32_t metatraffic_unicast_port(int64_t domain, int participant_id) {
  return static_cast<uint32_t>(rtps_first_port(domain) + 10 + 2 * participant_id);
}
constexpr uint32_t user_unicast_port(int64_t domain, int participant_id) {
  return static_cast<uint32_t>(rtps_first_port(domain) + 11 + 2 * participant_id);
}

}  // namespace sbw
