#pragma once
// The one step rule, for lockstep, real time and the test harness alike:
// fetch the component's inputs for step k, call step(), check every output
// for finiteness, publish them. A diverged or failed step publishes nothing.
// What differs between the modes - which sample an input takes, whether to
// wait, what is timed and what an overrun does - is the StepMode.

#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "runtime/graph.h"
#include "runtime/realtime.h"
#include "runtime/run_outcome.h"

namespace sbw {

class StepMode {
 public:
  enum class Fetch { kReady, kSkip, kFailed };
  virtual ~StepMode() = default;
  // Makes the inputs of step `k` current; kFailed fills `failure`.
  virtual Fetch fetch_inputs(GraphNode& node, int64_t k, RunOutcome& failure) = 0;
  virtual void begin_compute(GraphNode& node) {}
  // After a successful step(): false (with `failure`) stops the run.
  virtual bool end_compute(GraphNode& node, const StepContext& ctx, bool step_ok, RunOutcome& failure) { return true; }
  // Publication time stamped in the headers (0 in lockstep).
  virtual int64_t publish_time_ns() const { return 0; }
};

// Lockstep: the exact producer step, waiting for it if the transport blocks.
class LockstepMode final : public StepMode {
 public:
  Fetch fetch_inputs(GraphNode& node, int64_t k, RunOutcome& failure) override;
};

// Real time: step k is released at start + k T; delayed inputs never wait,
// same-step inputs wait until the component's deadline at most; late and
// stale inputs, overruns and timing are counted; overruns follow the policy.
class RealtimeMode final : public StepMode {
 public:
  RealtimeMode(const RealtimeOptions& options, int64_t period_ns, std::map<std::string, ComponentTiming>& timing)
      : options_(options), period_(period_ns), timing_(timing) {}
  void release(int64_t k);
  SteadyClock::time_point release_time() const { return release_; }
  // realtime.pause_after_us: if step `k` begins more than `after` late, moves
  // every release of the run later by the whole periods it is behind (shared
  // with the other processes) and releases `k` again. True if it paused.
  bool pause_if_late(int64_t k, std::chrono::nanoseconds after, int64_t& paused_ns);
  // The shifts of the releases seen (ComponentTiming::release_shifts).
  const std::vector<std::pair<int64_t, int64_t>>& release_shifts() const { return shifts_; }

  Fetch fetch_inputs(GraphNode& node, int64_t k, RunOutcome& failure) override;
  void begin_compute(GraphNode& node) override;
  bool end_compute(GraphNode& node, const StepContext& ctx, bool step_ok, RunOutcome& failure) override;
  int64_t publish_time_ns() const override;

 private:
  const RealtimeOptions& options_;
  std::chrono::nanoseconds period_;
  std::map<std::string, ComponentTiming>& timing_;
  SteadyClock::time_point release_;
  // Of the node being stepped.
  RealtimePolicy policy_;
  SteadyClock::time_point deadline_, begin_;
  bool late_ = false, stale_ = false;
  int64_t oldest_publish_ = 0;
  int64_t extra_ns_ = 0;  // injected by timing faults this step
  int64_t shift_ns_ = 0;  // the pause shift of the current release
  std::vector<std::pair<int64_t, int64_t>> shifts_;
};

// Runs step `k` of one component if it is due (k is a multiple of its
// `every`). True if it ran (or was not due, or was skipped); false with
// `failure` filled in if the run must stop.
bool step_once(GraphNode& node, int64_t k, int64_t period_ns, StepMode& mode, RunOutcome& failure);

}  // namespace sbw
