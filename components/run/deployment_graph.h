#pragma once
// From a deployment to its components, built once per process: every
// component of the deployment (remaps applied), each knowing the run's faults
// and - one that reads every topic, the recorder - the topics the others
// publish. The wiring is checked over all of them (every input has a
// producer, the types agree, no same-step cycle) and their topology kept
// (who publishes and reads which topic): a launcher plans the processes from
// it, a process checks the whole loop with it and runs its own components.
// Components that do not run in this process are built without files (idle).
//
// RunGraph wires the components that run here over a transport, with the
// sensor, communication and timing faults attached to the inputs and steps
// they act on.

#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "deployment/deployment.h"
#include "runtime/executor.h"
#include "runtime/fault_set.h"
#include "runtime/registry.h"

namespace sbw {

// Who produces and who reads each topic, over the whole deployment.
struct DeploymentTopics {
  struct Producer {
    std::string component;
    int64_t every = 1;
    const TopicType* type = nullptr;
  };
  std::map<std::string, Producer> producer;                      // topic -> producer
  std::map<std::string, std::set<std::string>> readers;          // topic -> reading components
  std::map<std::pair<std::string, std::string>, int64_t> delay;  // (topic, reader) -> 0 same step, 1 delayed
  std::map<std::string, int64_t> every;                          // component -> runs every N steps
};

// What the components that run here get: where they write, the caller's
// files by role (BuildContext::files), and which process they are ("": every
// component runs here, a one-process run).
struct BuildOptions {
  std::string out_dir;
  std::map<std::string, std::string> files;
  std::string process;
  // false: the components are not wired (their inputs need no producers) -
  // a test of one component alone (tests/test_support/component_harness.h).
  bool check_wiring = true;
};

class DeploymentGraph {
 public:
  // Builds and checks; throws ConfigError at the offending key.
  DeploymentGraph(const Deployment& d, const ComponentRegistry& registry, const BuildOptions& options = {});
  DeploymentGraph(const DeploymentGraph&) = delete;
  DeploymentGraph& operator=(const DeploymentGraph&) = delete;

  const Deployment& deployment() const { return d_; }
  const ComponentRegistry& registry() const { return registry_; }
  // The whole deployment's execution order (the wiring is checked).
  const std::vector<std::string>& order() const { return order_; }
  const DeploymentTopics& topics() const { return topics_; }
  const std::shared_ptr<const FaultSet>& faults() const { return faults_; }
  const std::string& process() const { return options_.process; }
  // Whether `component` only observes the run (ComponentRole::kObserver).
  bool is_observer(const std::string& component) const;
  // The components that run here, handed over once (to RunGraph).
  std::vector<ScheduledComponent> take_components();

 private:
  const Deployment d_;
  const ComponentRegistry& registry_;
  const BuildOptions options_;
  std::shared_ptr<const FaultSet> faults_;
  std::vector<ScheduledComponent> built_;  // every component, in deployment order
  std::vector<std::string> order_;
  DeploymentTopics topics_;
  bool taken_ = false;
};

// The components that run here, wired over `transport`, with their faults attached.
class RunGraph {
 public:
  RunGraph(DeploymentGraph& graph, Transport& transport, const std::map<std::string, RemoteProducer>& remote = {});
  Executor& executor() { return *executor_; }
  const Executor& executor() const { return *executor_; }
  // What the components contribute, and how often each fault acted on a delivery.
  RunResults results() const;

 private:
  std::shared_ptr<const FaultSet> faults_;
  std::unique_ptr<Executor> executor_;
};

}  // namespace sbw
