#pragma once
// Wiring a set of components into an executable graph: outputs and inputs
// are matched by topic name, the topic types must agree, every required
// input needs a producer (here or, in a distributed run, in another
// process), and same-step edges must form a DAG. The result is the
// components in execution order with their inputs bound to channels.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "runtime/component.h"
#include "runtime/delivery_chain.h"
#include "runtime/faults.h"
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

// One input of a wired component.
struct WiredInput {
  InputPortBase* port = nullptr;
  int64_t producer_every = 1;
  std::string producer;
  std::shared_ptr<DeliveryChain> faults;  // sensor and communication faults on this input (or none)
  // The producer step an input reads at step k: k (same step) or k-1
  // (delayed), at the producer's last release; < 0: the initial value.
  int64_t wanted_step(int64_t k) const {
    int64_t want = port->delay() == Delay::kSameStep ? k : k - 1;
    if (producer_every != 1 && want >= 0) want = (want / producer_every) * producer_every;
    return want;
  }
};

struct GraphNode {
  ScheduledComponent scheduled;
  std::vector<WiredInput> inputs;
  bool idle = false;                                         // Component::idle(): never stepped
  std::vector<std::shared_ptr<TimingEffect>> timing_faults;  // real time only
  Component& component() const { return *scheduled.component; }
};

// A wiring problem of one component's ports: the deployment layer, which
// knows where that component is declared, names the file and line.
class WiringError : public ConfigError {
 public:
  WiringError(std::string component, const std::string& message)
      : ConfigError(message), component_(std::move(component)) {}
  const std::string& component() const { return component_; }

 private:
  std::string component_;
};

// Throws WiringError on a missing or duplicate producer, a type mismatch, or
// a same-step cycle (with the names on it). Topics in `remote` are produced
// in another process and read through the transport. Seals every component.
// execution_order() checks the same and only orders: the components stay
// unbound, to be wired later (one build of a deployment's components serves
// both its check and its run: run/deployment_graph.h).
std::vector<GraphNode> wire_graph(std::vector<ScheduledComponent> components, Transport& transport,
                                  const RunIdentity& identity, const std::map<std::string, RemoteProducer>& remote);
std::vector<std::string> execution_order(const std::vector<ScheduledComponent>& components,
                                         const std::map<std::string, RemoteProducer>& remote = {});

}  // namespace sbw
