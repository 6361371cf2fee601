#pragma once
// Eclipse Cyclone DDS (Debian cyclonedds-dev, 0.10) as the DDS transport's
// middleware (dds/middleware.h), `dds.implementation: cyclonedds`.
//
// Why a second implementation: its round trip is at the machine's floor
// where Fast DDS 2.9's is several times it (docs/benchmarks/distributed-experiments.md,
// "Fast DDS and Cyclone DDS side by side").
//
// - Type support: the C types and descriptors idlc generates from the
//   project's IDL (CMake, at build time), looked up by type name. Samples
//   cross between our C++ types and the C ones through their CDR bytes (Fast
//   CDR on our side, Cyclone's CDR stream on the other), so both sides of a
//   mixed run see the same bytes.
// - QoS: as the Fast DDS middleware's - reliable, keep-all data with the same
//   history bound, volatile; progress keep-last-1, transient local.
// - Discovery: unicast only, the participant index of the process (the same
//   RTPS ports as Fast DDS), the run's peers as exact "address:port" pairs,
//   no multicast, the deployment's lease.
// - No DDS Security (the deployment is refused with an error naming it).

#include <memory>

#include "dds/middleware.h"

namespace sbw {

// Throws std::runtime_error naming the process if the participant cannot start.
std::unique_ptr<Middleware> create_cyclonedds_middleware(const DdsSettings& settings, const ProcessPlan& plan);

}  // namespace sbw
