#pragma once
// The DDS transport: the same Channel interface as the local transport, so
// components run unchanged in one process per component (or process group).
// It is written against dds/middleware.h; each process's DDS implementation
// (Fast DDS by default, or Cyclone DDS: `dds.implementation`) is behind it,
// and both put the same bytes on the wire, so one run may mix them.
//
// - Channels: every sample published is kept for local readers; a sample
//   from another process is taken from its reader, checked (run id,
//   deployment hash, finite fields) and kept by step.
// - Run control: each process publishes StepProgress (ready, end, failure)
//   on `progress`. Before step k a process waits until the peers of its
//   lookahead gates have completed step k - lookahead (so a source cannot
//   run away), from their step reports on `steps_<process>`; a peer that
//   fails or disappears stops the run with a message naming it and the step.
// - Start: connect() is a barrier (every endpoint matched, every peer
//   ready); agree_start_time() the real-time release of step 0.

#include <memory>
#include <string>

#include "dds/dds_settings.h"
#include "runtime/process_plan.h"
#include "runtime/transport.h"

namespace sbw {

class DdsTransport final : public Transport {
 public:
  // Throws std::runtime_error if DDS cannot start.
  DdsTransport(const DdsSettings& settings, const ProcessPlan& plan);
  ~DdsTransport() override;

  std::string name() const override { return "dds"; }
  std::shared_ptr<Channel> open_channel(const std::string& topic, const TopicType& type) override;

  // Blocks until every endpoint is matched and every peer is ready; a failed
  // outcome names who is missing after match_timeout.
  RunOutcome connect() override;
  // The process with index 0 proposes "now + delay", on its monotonic clock
  // (which the processes of its host use: the same instant to the
  // nanosecond) and on the system clock (which the other hosts use: this
  // needs synchronised clocks, NTP/PTP).
  SteadyClock::time_point agree_start_time(double delay_s) override;
  bool before_step(int64_t step, RunOutcome& failure) override;
  void after_step(int64_t step) override;
  // dds.step_on_receive: the loop runs as a fiber (dds/loop_fiber.h) that the
  // middleware thread which received a sample resumes while the loop waits
  // for it; the calling thread resumes it for timeouts and release times.
  RunOutcome drive(const std::function<RunOutcome()>& loop) override;
  void set_loop_thread_setup(std::function<void()> setup) override;
  void sleep_until(SteadyClock::time_point t) override;
  void finish(const RunOutcome& outcome) override;
  TransportStats stats() const override;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// After every process of a run on this host has ended (the transport's
// cleanup, components/builtin/builtin_transports.cc): removes what Fast DDS
// processes leave in shared memory - `fastdds shm clean`, and with
// `whole_run` the domain's port files too.
void clean_up_after_run(const DdsSettings& s, const std::vector<std::string>& processes, bool whole_run);

// Removes the shared-memory port files of a DDS domain. Only safe when no
// process uses the domain any more: the launcher calls it (through the
// transport type's cleanup) after every process of the run has exited (a
// killed process leaves its peers' ports referenced, which `fastdds shm clean`
// does not remove).
void remove_shared_memory_ports(int64_t domain_id);

}  // namespace sbw
