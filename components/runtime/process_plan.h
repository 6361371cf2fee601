#pragma once
// One process of a distributed run, as the launcher planned it: who it is,
// who its peers are, and which topics it sends and receives. The contract
// between the application (which plans) and a multi-process transport
// (which connects); nothing in it is specific to one middleware.

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "runtime/topic_type.h"

namespace sbw {

struct ProcessPeer {
  std::string process;
  std::string address;  // IPv4 of its host
  int index = 0;        // its DDS participant id (launch/process_planner.h participant_ids)
};

// Where one topic of this process comes from and goes to.
struct TopicRoute {
  std::string topic;
  const TopicType* type = nullptr;
  bool local_producer = false;              // produced in this process
  std::vector<std::string> remote_readers;  // processes that read it (local producer)
  std::string producer;                     // the producing component (remote producer)
  std::string producer_process;             // and its process
};

struct ProcessPlan {
  std::string self;                // this process's name
  int index = 0;                   // its DDS participant id (launch/process_planner.h participant_ids)
  std::string address;             // this host's address
  std::vector<ProcessPeer> peers;  // every other process of the run
  // Lockstep: the peers this process must not run `lookahead` steps ahead of
  // (those its inputs do not hold back already), and whether any peer waits
  // for this one's running progress reports (launch/lookahead_gates.h).
  std::vector<std::string> lookahead_peers;
  bool reports_progress = true;  // on steps_topic(self)
  std::vector<TopicRoute> routes;
  uint64_t run_id = 0;
  uint64_t deployment_hash = 0;
  bool realtime = false;                    // paced: no lookahead waits; a failed peer does not stop us
  const std::atomic<bool>* stop = nullptr;  // waits give up when it becomes true
};

// The topic of `process`'s running step reports in lockstep (dds/dds_transport.cc),
// which only the peers that wait for it read. On the wire: sbw_steps_<process>.
inline std::string steps_topic(const std::string& process) { return "steps_" + process; }

}  // namespace sbw
