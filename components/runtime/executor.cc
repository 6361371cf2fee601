#include "runtime/executor.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <thread>

#include "runtime/config.h"

namespace sbw {
namespace {

struct Producer {
  std::size_t node;
  OutputPortBase* port;
};

// Finds one cycle among same-step edges (adjacency: producer -> consumers)
// restricted to `remaining` nodes; returns the names on it, closed.
std::vector<std::size_t> find_cycle(const std::vector<std::vector<std::size_t>>& consumers,
                                    const std::vector<bool>& remaining) {
  std::size_t n = consumers.size();
  std::vector<int> state(n, 0);  // 0 new, 1 on stack, 2 done
  std::vector<std::size_t> stack;
  std::vector<std::size_t> cycle;
  std::function<bool(std::size_t)> dfs = [&](std::size_t v) {
    state[v] = 1;
    stack.push_back(v);
    for (std::size_t w : consumers[v]) {
      if (!remaining[w]) continue;
      if (state[w] == 1) {
        auto it = std::find(stack.begin(), stack.end(), w);
        cycle.assign(it, stack.end());
        cycle.push_back(w);
        return true;
      }
      if (state[w] == 0 && dfs(w)) return true;
    }
    stack.pop_back();
    state[v] = 2;
    return false;
  };
  for (std::size_t v = 0; v < n; ++v)
    if (remaining[v] && state[v] == 0 && dfs(v)) break;
  return cycle;
}

}  // namespace

Executor::Executor(std::vector<ScheduledComponent> components, Transport& transport, RunIdentity identity,
                   const std::map<std::string, RemoteProducer>& remote)
    : identity_(identity), transport_(transport) {
  const std::size_t n = components.size();
  std::map<std::string, Producer> producers;
  for (std::size_t i = 0; i < n; ++i) {
    Component& c = *components[i].component;
    if (components[i].every < 1) throw ConfigError(fmt::format("component '{}': every must be >= 1", c.name()));
    for (OutputPortBase* out : c.outputs()) {
      auto [it, fresh] = producers.emplace(out->topic(), Producer{i, out});
      if (!fresh) {
        const Component& other = *components[it->second.node].component;
        throw ConfigError(fmt::format("topic '{}' is published twice: by output '{}' of '{}' and output '{}' of '{}'",
                                      out->topic(), it->second.port->name(), other.name(), out->name(), c.name()));
      }
    }
  }

  // Same-step dependency graph and the producer rate of each input.
  std::vector<std::vector<std::size_t>> consumers(n);
  std::vector<int> pending(n, 0);
  std::vector<std::vector<Input>> inputs(n);
  for (std::size_t i = 0; i < n; ++i) {
    Component& c = *components[i].component;
    for (InputPortBase* in : c.inputs()) {
      auto it = producers.find(in->topic());
      if (it == producers.end()) {
        auto r = remote.find(in->topic());
        if (r != remote.end()) {
          inputs[i].push_back(Input{in, r->second.every, r->second.component, nullptr});
          continue;
        }
      }
      if (it == producers.end())
        throw ConfigError(fmt::format("input '{}' of component '{}' reads topic '{}', which no component publishes",
                                      in->name(), c.name(), in->topic()));
      const Producer& p = it->second;
      const Component& pc = *components[p.node].component;
      if (p.port->kind() != in->kind())
        throw ConfigError(fmt::format(
            "type mismatch on topic '{}': output '{}' of '{}' publishes {}, input '{}' of '{}' expects {}", in->topic(),
            p.port->name(), pc.name(), topic_kind_name(p.port->kind()), in->name(), c.name(),
            topic_kind_name(in->kind())));
      inputs[i].push_back(Input{in, components[p.node].every, pc.name(), nullptr});
      if (in->delay() == Delay::kSameStep) {
        consumers[p.node].push_back(i);
        ++pending[i];
      }
    }
  }

  // Kahn's algorithm, stable: among ready components, declaration order.
  std::vector<std::size_t> order;
  std::vector<bool> remaining(n, true);
  while (order.size() < n) {
    bool progressed = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (!remaining[i] || pending[i] != 0) continue;
      remaining[i] = false;
      order.push_back(i);
      for (std::size_t w : consumers[i]) --pending[w];
      progressed = true;
      break;
    }
    if (!progressed) {
      std::vector<std::size_t> cycle = find_cycle(consumers, remaining);
      std::vector<std::string> names;
      for (std::size_t v : cycle) names.push_back(components[v].component->name());
      throw ConfigError(fmt::format("same-step cycle: {} (make one of these inputs delayed)", fmt::join(names, " -> ")));
    }
  }

  for (std::size_t i : order) {
    Component& c = *components[i].component;
    for (OutputPortBase* out : c.outputs())
      out->bind(transport.open_channel(out->topic(), out->kind()), identity_.run_id, c.name(),
                identity_.deployment_hash);
    for (Input& in : inputs[i]) {
      std::shared_ptr<ChannelBase> ch = transport.open_channel(in.port->topic(), in.port->kind());
      in.channel = ch.get();
      in.port->bind(ch);
    }
    nodes_.push_back(Node{std::move(components[i]), std::move(inputs[i])});
  }
}

const char* outcome_code_name(RunOutcome::Code code) {
  switch (code) {
    case RunOutcome::Code::kCompleted: return "completed";
    case RunOutcome::Code::kDiverged: return "diverged";
    case RunOutcome::Code::kFailed: break;
  }
  return "failed";
}

RunOutcome::Code outcome_code_of(const std::string& name) {
  if (name == "completed") return RunOutcome::Code::kCompleted;
  if (name == "diverged") return RunOutcome::Code::kDiverged;
  return RunOutcome::Code::kFailed;
}

RunOutcome Executor::begin_step(int64_t k, const std::atomic<bool>* stop) {
  if (stop != nullptr && stop->load())
    return {RunOutcome::Code::kFailed, k, "", fmt::format("step {}: interrupted (stop requested)", k)};
  std::string error;
  if (!transport_.before_step(k, error)) return {RunOutcome::Code::kFailed, k, "", fmt::format("step {}: {}", k, error)};
  RunOutcome ok;
  ok.steps_completed = k;
  return ok;
}

void Executor::end_step(int64_t k, RunOutcome& outcome, const std::function<void(int64_t)>& progress,
                        int64_t progress_every) {
  if (outcome.completed()) {
    outcome.steps_completed = k + 1;
    transport_.after_step(k);
  }
  if (progress && progress_every > 0 && (k + 1) % progress_every == 0) progress(k + 1);
}

RunOutcome Executor::step_failure(const Component& c, const StepContext& ctx, const StepStatus& status) {
  return {status.code == StepStatus::Code::kDiverged ? RunOutcome::Code::kDiverged : RunOutcome::Code::kFailed,
          ctx.step, c.name(), fmt::format("step {} (t = {} s): {}", ctx.step, ctx.time, status.message)};
}

RunOutcome Executor::publish_outputs(Component& c, const StepContext& ctx, int64_t publish_time_ns) {
  // Check every output before sending any: a diverged step publishes nothing.
  for (OutputPortBase* out : c.outputs()) {
    const std::string bad = out->stamp(ctx.step, publish_time_ns);
    if (!bad.empty())
      return {RunOutcome::Code::kDiverged, ctx.step, c.name(),
              fmt::format("step {} (t = {} s): output '{}' field '{}' is not finite", ctx.step, ctx.time, out->name(),
                          bad)};
  }
  for (OutputPortBase* out : c.outputs()) {
    const std::string why = out->publish();
    if (!why.empty())
      return {RunOutcome::Code::kFailed, ctx.step, c.name(),
              fmt::format("step {}: output '{}' on topic '{}': {}", ctx.step, out->name(), out->topic(), why)};
  }
  return {};
}

std::vector<std::string> Executor::order() const {
  std::vector<std::string> names;
  for (const Node& n : nodes_) names.push_back(n.scheduled.component->name());
  return names;
}

Component* Executor::find(const std::string& name) const {
  for (const Node& n : nodes_)
    if (n.scheduled.component->name() == name) return n.scheduled.component.get();
  return nullptr;
}

RunOutcome Executor::run(int64_t steps, const std::function<void(int64_t)>& progress, int64_t progress_every,
                         const std::atomic<bool>* stop) {
  RunOutcome outcome;
  const double period_s = static_cast<double>(identity_.period_ns) * 1e-9;
  for (int64_t k = 0; k < steps && outcome.completed(); ++k) {
    outcome = begin_step(k, stop);
    if (!outcome.completed()) break;
    for (Node& node : nodes_) {
      const int64_t every = node.scheduled.every;
      if (k % every != 0) continue;
      Component& c = *node.scheduled.component;
      for (const Input& in : node.inputs) {
        int64_t want = in.port->delay() == Delay::kSameStep ? k : k - 1;
        if (want >= 0) want = (want / in.producer_every) * in.producer_every;
        if (!in.port->fetch(want)) {
          const std::string why = in.channel->failure();
          outcome = {RunOutcome::Code::kFailed, k, c.name(),
                     fmt::format("step {}: input '{}' of '{}' got no sample of step {} from '{}' on topic '{}'{}{}", k,
                                 in.port->name(), c.name(), want, in.producer, in.port->topic(),
                                 why.empty() ? "" : ": ", why)};
          break;
        }
      }
      if (!outcome.completed()) break;
      StepContext ctx{k, static_cast<double>(k * identity_.period_ns) * 1e-9, period_s * static_cast<double>(every)};
      const StepStatus status = c.step(ctx);
      if (!status.is_ok()) {
        outcome = step_failure(c, ctx, status);
        break;
      }
      outcome = publish_outputs(c, ctx, 0);
      if (!outcome.completed()) break;
    }
    end_step(k, outcome, progress, progress_every);
  }
  for (Node& node : nodes_) node.scheduled.component->finish();
  return outcome;
}

RunOutcome Executor::run_realtime(int64_t steps, const RealtimeOptions& options,
                                  std::map<std::string, ComponentTiming>& timing,
                                  const std::function<void(int64_t)>& progress, int64_t progress_every,
                                  const std::atomic<bool>* stop) {
  using Clock = std::chrono::steady_clock;
  auto ns_since_epoch = [](Clock::time_point t) {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
  };
  RunOutcome outcome;
  const double period_s = static_cast<double>(identity_.period_ns) * 1e-9;
  const std::chrono::nanoseconds period(identity_.period_ns);
  for (Node& node : nodes_) {
    for (OutputPortBase* out : node.scheduled.component->outputs()) out->set_keep_previous(true);
    ComponentTiming& t = timing[node.scheduled.component->name()];
    t.compute_us.reserve(static_cast<std::size_t>(steps / node.scheduled.every + 1));
    t.input_age_us.reserve(static_cast<std::size_t>(steps / node.scheduled.every + 1));
  }
  for (int64_t k = 0; k < steps && outcome.completed(); ++k) {
    outcome = begin_step(k, stop);
    if (!outcome.completed()) break;
    const Clock::time_point release = options.start + k * period;
    std::this_thread::sleep_until(release);  // absolute: no drift
    for (Node& node : nodes_) {
      const int64_t every = node.scheduled.every;
      if (k % every != 0) continue;
      Component& c = *node.scheduled.component;
      auto pol = options.policies.find(c.name());
      const RealtimePolicy policy = pol == options.policies.end() ? RealtimePolicy{} : pol->second;
      ComponentTiming& t = timing[c.name()];
      const Clock::time_point deadline = release + every * period;
      bool late = false, stale = false, never_received = false;
      int64_t oldest_publish = 0;
      for (const Input& in : node.inputs) {
        int64_t want = in.port->delay() == Delay::kSameStep ? k : k - 1;
        if (want >= 0) want = (want / in.producer_every) * in.producer_every;
        // Delayed inputs are due at release: never wait for them.
        const Clock::time_point wait_until = in.port->delay() == Delay::kSameStep ? deadline : Clock::now();
        const int64_t got = in.port->fetch_newest(want, wait_until);
        if (got != want && want >= 0) late = true;
        // A same-step input that has never delivered blocks the step. A delayed one
        // keeps its declared initial value until its first sample, as at k = 0:
        // blocking on it would deadlock a loop whose first step was missed
        // (observer waits for the controller's command, the controller for the estimate).
        if (got < 0 && want >= 0 && !in.port->has_received() && in.port->delay() == Delay::kSameStep)
          never_received = true;
        if (in.port->has_fail_safe() && want >= 0 && (got < 0 ? want + 1 : want - got) > policy.stale_limit) {
          in.port->use_initial();  // fail-safe input
          stale = true;
          if (t.first_stale.empty())
            t.first_stale = fmt::format("step {}: input '{}' from '{}' is {} steps old: using its fail-safe value", k,
                                        in.port->name(), in.producer, got < 0 ? want + 1 : want - got);
        }
        const int64_t published = in.port->current_publish_time_ns();
        if (published > 0 && (oldest_publish == 0 || published < oldest_publish)) oldest_publish = published;
      }
      if (never_received && !stale) {
        // An input has never delivered: running on default samples would be
        // garbage (mu = 0, ...). Skip the step; it counts as a deadline miss.
        ++t.steps;
        ++t.deadline_misses;
        continue;
      }
      const Clock::time_point begin = Clock::now();
      if (oldest_publish > 0)
        t.input_age_us.push_back(static_cast<float>(ns_since_epoch(begin) - oldest_publish) * 1e-3f);
      StepContext ctx{k, static_cast<double>(k * identity_.period_ns) * 1e-9, period_s * static_cast<double>(every)};
      StepStatus status = c.step(ctx);
      const Clock::time_point end = Clock::now();
      t.compute_us.push_back(std::chrono::duration<float, std::micro>(end - begin).count());
      ++t.steps;
      t.deadline_misses += late ? 1 : 0;
      t.stale_steps += stale ? 1 : 0;
      if (!status.is_ok()) {
        outcome = step_failure(c, ctx, status);
        break;
      }
      if (end > deadline) {
        ++t.overruns;
        if (policy.overrun == RealtimePolicy::Overrun::kAbort) {
          outcome = {RunOutcome::Code::kFailed, k, c.name(),
                     fmt::format("step {}: overran its deadline by {:.1f} us (overrun policy: abort)", k,
                                 std::chrono::duration<double, std::micro>(end - deadline).count())};
          break;
        }
        for (OutputPortBase* out : c.outputs()) {
          if (policy.overrun == RealtimePolicy::Overrun::kHold) out->restore_previous();
          if (policy.overrun == RealtimePolicy::Overrun::kFailSafe) out->set_fail_safe();
        }
      }
      outcome = publish_outputs(c, ctx, ns_since_epoch(Clock::now()));
      if (!outcome.completed()) break;
    }
    end_step(k, outcome, progress, progress_every);
  }
  for (Node& node : nodes_) node.scheduled.component->finish();
  return outcome;
}

}  // namespace sbw
