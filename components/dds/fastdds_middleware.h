#pragma once
// eProsima Fast DDS as the DDS transport's middleware (dds/middleware.h):
//
// - Type support: one generic TopicDataType over the runtime's TopicType
//   (dds/erased_topic_type.h), so a new topic type needs no line here.
// - Receive path: WaitSet + take_next_sample (no listener callbacks).
// - QoS: reliable, keep-all with bounded resource limits, 100 ms heartbeat,
//   synchronous publish, data-sharing off (see docs/benchmarks/distributed-experiments.md).
// - Discovery: unicast only. Every participant has a fixed participant id
//   (its process's index in the deployment), so the initial peers are exact
//   (host address, metatraffic port) pairs; no multicast is sent.
// - Transports: shared memory (optional) and UDPv4 on the host's address.
// - DDS Security (dds/dds_security.h) when the deployment enables it.

#include <memory>

#include "dds/middleware.h"

namespace sbw {

// Throws std::runtime_error naming the process (and under security the file) if the participant cannot start.
std::unique_ptr<Middleware> create_fastdds_middleware(const DdsSettings& settings, const ProcessPlan& plan);

}  // namespace sbw
