#pragma once
// Before a launch starts anything: the UDP ports its DDS participants will
// bind must be free. Our participants use the RTPS well-known ports of their
// participant ids 0 .. processes-1 (dds/rtps_ports.h).
// A DDS tool outside the run that took one of them first (Cyclone DDS with
// participant index 0 or "auto" does) makes the run fail at step 0 with
// a misleading timeout; this check names the port and what to do instead
// (docs/interop.md).

#include <map>
#include <string>

#include "deployment/deployment.h"

namespace sbw {

// Throws ConfigError naming the first busy port, its participant id and process.
// `ids`: every process's participant id (launch/process_planner.h participant_ids);
// `host`: only the processes placed there ("" = all).
void check_participant_ports_free(const Deployment& d, const std::map<std::string, int>& ids, const std::string& host);

}  // namespace sbw
