#pragma once
// The Fast DDS transport: the same Channel<T> interface as the local
// transport, so components run unchanged in one process per component.
//
// - Receive path: WaitSet + take_next_sample (no listener callbacks).
// - QoS: reliable, keep-all with bounded resource limits, 100 ms heartbeat,
//   synchronous publish, data-sharing off (see docs/distributed.md).
// - Discovery: unicast only. Every participant has a fixed participant id
//   (its component's index in the deployment), so the initial peers are
//   exact (host address, metatraffic port) pairs; no multicast is sent.
// - Run control: each process publishes StepProgress. Before step k a
//   process waits until every peer has completed step k - lookahead (so a
//   source cannot run away); a peer that fails or disappears stops the run
//   with a message naming it and the step.
// Only this library links Fast DDS.

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "runtime/deployment.h"
#include "runtime/executor.h"
#include "runtime/transport.h"

namespace sbw {

// Where one topic of this process comes from and goes to.
struct DdsTopicRoute {
  std::string topic;
  TopicKind kind = TopicKind::kReference;
  bool local_producer = false;
  std::vector<std::string> remote_readers;  // components in other processes that read it
  std::string remote_producer;              // component in another process that writes it ("" if local)
};

struct DdsPeer {
  std::string component;
  std::string address;
  int participant_id = 0;
};

struct DdsProcessPlan {
  std::string self;  // the component this process runs
  int participant_id = 0;
  std::string address;          // this host's address
  std::vector<DdsPeer> peers;   // every other process of the run
  std::vector<DdsTopicRoute> routes;
  DdsSettings settings;
  uint64_t run_id = 0;
  uint64_t deployment_hash = 0;
};

class DdsTransport final : public Transport {
 public:
  explicit DdsTransport(const DdsProcessPlan& plan);  // throws std::runtime_error if DDS cannot start
  ~DdsTransport() override;

  std::string name() const override { return "dds"; }
  std::shared_ptr<ChannelBase> open_channel(const std::string& topic, TopicKind kind) override;

  // Blocks until every endpoint is matched and every peer is ready; throws
  // std::runtime_error naming who is missing after match_timeout.
  void wait_for_peers();
  bool before_step(int64_t step, std::string& error) override;
  void after_step(int64_t step) override;
  // Announces how this process ended and waits (bounded) until its samples are acknowledged.
  void finish(const RunOutcome& outcome);

  // Waits (barrier, reads, lookahead) give up when *stop becomes true.
  void set_stop_flag(const std::atomic<bool>* stop);
  // Real-time mode: no lookahead waits, and a failed peer does not stop this process.
  void set_realtime(bool on);
  // Real-time mode, after wait_for_peers(): the release time of step 0, the
  // same instant for every process. The process with participant id 0
  // proposes "now + delay" on the system clock; on several hosts this needs
  // synchronised clocks (NTP/PTP). Throws after match_timeout.
  std::chrono::steady_clock::time_point agree_start_time(double delay_s);
  // The first failure a peer reported ("" if none).
  std::string peer_failure() const;

  int64_t rejected_samples() const;
  std::string first_rejection() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// Removes the shared-memory port files of a DDS domain. Only safe when no
// process uses the domain any more: the launcher calls it after every
// component process has exited (a killed process leaves its peers' ports
// referenced, which `fastdds shm clean` does not remove).
void remove_shared_memory_ports(int64_t domain_id);

}  // namespace sbw
