#include "runtime/step.h"
#include "runtime/step_time.h"

#include <fmt/format.h>

namespace sbw {
namespace {

RunOutcome step_failure(const Component& c, const StepContext& ctx, const StepStatus& status) {
  return RunOutcome::failure(
      status.code == StepStatus::Code::kDiverged ? FailureKind::kDiverged : FailureKind::kStepFailed, ctx.step,
      c.name(), fmt::format("step {} (t = {} s): {}", ctx.step, round_to_ns(ctx.time), status.message));
}

// Stamps, checks and publishes the outputs of a step; true if all went out.
bool publish_outputs(Component& c, const StepContext& ctx, int64_t publish_time_ns, RunOutcome& failure) {
  // Check every output before sending any: a diverged step publishes nothing.
  for (OutputPortBase* out : c.outputs()) {
    if (out->stamp(ctx.step, publish_time_ns)) continue;
    failure = RunOutcome::failure(FailureKind::kNonFinite, ctx.step, c.name(),
                                  fmt::format("step {} (t = {} s): output '{}' field '{}' is not finite", ctx.step,
                                              round_to_ns(ctx.time), out->name(), out->first_non_finite()));
    return false;
  }
  for (OutputPortBase* out : c.outputs()) {
    if (out->publish()) continue;
    failure = RunOutcome::failure(
        FailureKind::kPublishFailed, ctx.step, c.name(),
        fmt::format("step {}: output '{}' on topic '{}': {}", ctx.step, out->name(), out->topic(), out->why_not()));
    return false;
  }
  return true;
}

// The component's step; an exception it throws is a failure of the run, not of the program.
StepStatus call_step(Component& c, const StepContext& ctx, RunOutcome& failure, bool& threw) {
  try {
    return c.step(ctx);
  } catch (const std::exception& e) {
    threw = true;
    failure =
        RunOutcome::failure(FailureKind::kException, ctx.step, c.name(),
                            fmt::format("step {} (t = {} s): threw: {}", ctx.step, round_to_ns(ctx.time), e.what()));
    return StepStatus::ok();
  }
}

void count_miss(ComponentTiming& t, int64_t k) {
  ++t.deadline_misses;
  t.missed_steps.push_back(k);
}

}  // namespace

StepMode::Fetch LockstepMode::fetch_inputs(GraphNode& node, int64_t k, RunOutcome& failure) {
  Component& c = node.component();
  for (const WiredInput& in : node.inputs) {
    const int64_t want = in.wanted_step(k);
    if (in.port->fetch(want)) [[likely]] {
      if (in.faults && want >= 0) in.port->deliver(in.faults->deliver(in.port->current(), want));
      continue;
    }
    const RunOutcome why = in.port->channel()->failure();
    const FailureKind kind = why.kind == FailureKind::kNone ? FailureKind::kMissingInput : why.kind;
    failure = RunOutcome::failure(
        kind, k, c.name(),
        fmt::format("step {}: input '{}' of '{}' got no sample of step {} from '{}' on topic '{}'{}{}", k,
                    in.port->name(), c.name(), want, in.producer, in.port->topic(), why.message.empty() ? "" : ": ",
                    why.message),
        why.peer.empty() ? in.producer : why.peer);
    return Fetch::kFailed;
  }
  return Fetch::kReady;
}

void RealtimeMode::release(int64_t k) {
  const int64_t shift = options_.pause_shift_ns != nullptr ? options_.pause_shift_ns->load() : 0;
  if (shift != shift_ns_) {
    shift_ns_ = shift;
    shifts_.emplace_back(k, shift);
  }
  release_ = options_.start + k * period_ + std::chrono::nanoseconds(shift);
}

bool RealtimeMode::pause_if_late(int64_t k, std::chrono::nanoseconds after, int64_t& paused_ns) {
  if (options_.pause_shift_ns == nullptr) return false;
  for (;;) {
    const std::chrono::nanoseconds late = SteadyClock::now() - release_;
    if (late <= after) return false;
    // Whole periods: the releases stay on the run's grid, so the processes
    // that follow the shift later agree with this one on every step's release.
    const int64_t by = late / period_ * period_.count();
    int64_t expected = shift_ns_;
    if (options_.pause_shift_ns->compare_exchange_strong(expected, shift_ns_ + by)) {
      release(k);
      paused_ns = by;
      return true;
    }
    release(k);  // another process paused first: look again from its shift
  }
}

StepMode::Fetch RealtimeMode::fetch_inputs(GraphNode& node, int64_t k, RunOutcome&) {
  Component& c = node.component();
  auto pol = options_.policies.find(c.name());
  policy_ = pol == options_.policies.end() ? RealtimePolicy{} : pol->second;
  ComponentTiming& t = timing_[c.name()];
  extra_ns_ = 0;
  for (const auto& f : node.timing_faults) {
    if (f->skip(k)) {  // a skipped step (timing fault): nothing runs, nothing is published
      ++t.steps;
      ++t.skipped_steps;
      return Fetch::kSkip;
    }
    extra_ns_ += f->extra_ns(k);
  }
  deadline_ = release_ + node.scheduled.every * period_;
  late_ = stale_ = false;
  bool never_received = false, skip_stale = false, waited_for_delayed = false;
  oldest_publish_ = 0;
  for (const WiredInput& in : node.inputs) {
    const int64_t want = in.wanted_step(k);
    // Delayed inputs are due at release: waited for only realtime.delayed_wait_us.
    const SteadyClock::time_point wait_until = in.port->delay() == Delay::kSameStep
                                                   ? deadline_
                                                   : release_ + std::chrono::microseconds(policy_.delayed_wait_us);
    const int64_t got = in.port->fetch_newest(want, wait_until);
    if (in.faults && got >= 0) in.port->deliver(in.faults->deliver(in.port->current(), got));
    if (got != want && want >= 0) late_ = true;
    if (got == want && want >= 0 && in.port->delay() != Delay::kSameStep &&
        in.port->current_publish_time_ns() > steady_ns(release_))
      waited_for_delayed = true;
    // A same-step input that has never delivered blocks the step. A delayed one
    // keeps its declared initial value until its first sample, as at k = 0:
    // blocking on it would deadlock a loop whose first step was missed
    // (observer waits for the controller's command, the controller for the estimate).
    if (got < 0 && want >= 0 && !in.port->has_received() && in.port->delay() == Delay::kSameStep) never_received = true;
    const int64_t age = got < 0 ? want + 1 : want - got;
    if (in.port->has_fail_safe() && want >= 0 && age > policy_.stale_limit) {
      in.port->use_initial();  // fail-safe input
      stale_ = true;
      if (t.first_stale.empty())
        t.first_stale = fmt::format("step {}: input '{}' from '{}' is {} steps old: using its fail-safe value", k,
                                    in.port->name(), in.producer, age);
    }
    // Late (got != want: an older sample, or none yet - the initial value's step
    // says nothing), or held by a delivery fault (the delivered sample's step).
    if (in.port->skips_step_when_stale() && want >= 0 &&
        (got != want || in.port->type().header(in.port->current()).step() != want))
      skip_stale = true;
    const int64_t published = in.port->current_publish_time_ns();
    if (published > 0 && (oldest_publish_ == 0 || published < oldest_publish_)) oldest_publish_ = published;
  }
  t.delayed_inputs_waited += waited_for_delayed ? 1 : 0;
  if (skip_stale) {  // nothing new to say at this step: publish nothing (WhenStale::kSkipStep)
    ++t.steps;
    if (late_) count_miss(t, k);  // not when a delivery fault held the sample
    ++t.stale_skipped_steps;
    return Fetch::kSkip;
  }
  if (never_received && !stale_) {
    // An input has never delivered: running on default samples would be
    // garbage (mu = 0, ...). Skip the step; it counts as a deadline miss.
    ++t.steps;
    count_miss(t, k);
    return Fetch::kSkip;
  }
  return Fetch::kReady;
}

void RealtimeMode::begin_compute(GraphNode& node) {
  begin_ = SteadyClock::now();
  if (oldest_publish_ > 0)
    timing_[node.component().name()].input_age_us.push_back(static_cast<float>(steady_ns(begin_) - oldest_publish_) *
                                                            1e-3f);
}

bool RealtimeMode::end_compute(GraphNode& node, const StepContext& ctx, bool step_ok, RunOutcome& failure) {
  Component& c = node.component();
  ComponentTiming& t = timing_[c.name()];
  if (extra_ns_ > 0) {  // injected compute time (timing fault): busy, as a slow step would be
    const SteadyClock::time_point until = SteadyClock::now() + std::chrono::nanoseconds(extra_ns_);
    while (SteadyClock::now() < until) {
    }
    ++t.injected_steps;
  }
  const SteadyClock::time_point end = SteadyClock::now();
  t.compute_us.push_back(std::chrono::duration<float, std::micro>(end - begin_).count());
  ++t.steps;
  if (late_) count_miss(t, ctx.step);
  t.stale_steps += stale_ ? 1 : 0;
  if (!step_ok || end <= deadline_) return true;
  ++t.overruns;
  t.overrun_steps.push_back(ctx.step);
  if (policy_.overrun == RealtimePolicy::Overrun::kAbort) {
    failure =
        RunOutcome::failure(FailureKind::kOverrun, ctx.step, c.name(),
                            fmt::format("step {}: overran its deadline by {:.1f} us (overrun policy: abort)", ctx.step,
                                        std::chrono::duration<double, std::micro>(end - deadline_).count()));
    return false;
  }
  for (OutputPortBase* out : c.outputs()) {
    if (policy_.overrun == RealtimePolicy::Overrun::kRepeat) out->restore_previous();
    if (policy_.overrun == RealtimePolicy::Overrun::kFailSafe) out->set_fail_safe();
  }
  return true;
}

int64_t RealtimeMode::publish_time_ns() const { return steady_ns(SteadyClock::now()); }

bool step_once(GraphNode& node, int64_t k, int64_t period_ns, StepMode& mode, RunOutcome& failure) {
  const int64_t every = node.scheduled.every;
  if (node.idle || (every != 1 && k % every != 0)) return true;
  Component& c = node.component();
  switch (mode.fetch_inputs(node, k, failure)) {
    case StepMode::Fetch::kFailed:
      return false;
    case StepMode::Fetch::kSkip:
      return true;
    case StepMode::Fetch::kReady:
      break;
  }
  const StepContext ctx{k, static_cast<double>(k * period_ns) * 1e-9,
                        static_cast<double>(period_ns) * 1e-9 * static_cast<double>(every),
                        static_cast<double>(period_ns) * 1e-9};
  mode.begin_compute(node);
  bool threw = false;
  const StepStatus status = call_step(c, ctx, failure, threw);
  if (threw) return false;
  if (!mode.end_compute(node, ctx, status.is_ok(), failure)) return false;
  if (!status.is_ok()) {
    failure = step_failure(c, ctx, status);
    return false;
  }
  return publish_outputs(c, ctx, mode.publish_time_ns(), failure);
}

}  // namespace sbw
