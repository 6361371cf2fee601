#pragma once
// The deterministic lockstep executor.
//
// Time is the integer step k of a base period; a component with `every = n`
// runs at k = 0, n, 2n, ... The executor wires ports by topic name, orders
// components so that every same-step producer runs before its consumers (a
// cycle is rejected with the names on it), and then, for each step, fetches
// each component's inputs (same-step: producer step k; delayed: k-1; from a
// slower producer: its last release), calls step(), stamps and checks the
// outputs, and publishes them. It never reads a clock.

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "runtime/component.h"
#include "runtime/transport.h"

namespace sbw {

struct ScheduledComponent {
  std::unique_ptr<Component> component;
  int64_t every = 1;  // runs every `every` base steps
};

struct RunIdentity {
  uint64_t run_id = 0;
  uint64_t deployment_hash = 0;
  int64_t period_ns = 1'000'000;
};

// A topic produced by a component of another process (distributed runs).
struct RemoteProducer {
  std::string component;
  int64_t every = 1;
};

struct RunOutcome {
  enum class Code { kCompleted, kDiverged, kFailed } code = Code::kCompleted;
  int64_t steps_completed = 0;  // steps 0 .. steps_completed-1 ran fully
  std::string component;        // who stopped the run (empty if completed)
  std::string message;
  bool completed() const { return code == Code::kCompleted; }
};

class Executor {
 public:
  // Wires and orders the components; throws ConfigError on a missing or
  // duplicate producer, a type mismatch, or a same-step cycle. Topics in
  // `remote` are produced in another process and read through the transport.
  Executor(std::vector<ScheduledComponent> components, Transport& transport, RunIdentity identity,
           const std::map<std::string, RemoteProducer>& remote = {});

  // Component names in execution order.
  std::vector<std::string> order() const;
  Component* find(const std::string& name) const;

  // Runs steps 0 .. steps-1 (stops early on divergence or failure), then
  // calls finish() on every component. `progress(k)` is called every
  // `progress_every` steps if given.
  // `stop`, if given, is polled between steps (signal handlers set it).
  RunOutcome run(int64_t steps, const std::function<void(int64_t)>& progress = {}, int64_t progress_every = 0,
                 const std::atomic<bool>* stop = nullptr);

 private:
  struct Input {
    InputPortBase* port;
    int64_t producer_every;
    std::string producer;
    ChannelBase* channel;
  };
  struct Node {
    ScheduledComponent scheduled;
    std::vector<Input> inputs;
  };

  std::vector<Node> nodes_;  // in execution order
  RunIdentity identity_;
  Transport& transport_;
};

}  // namespace sbw
