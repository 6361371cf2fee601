#pragma once
// From a deployment to a runnable graph: build the components (remaps
// applied, the deployment's topics and faults known to them), wire them over a
// transport, and attach the sensor, communication and timing faults to the
// inputs and steps they act on.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "runtime/deployment.h"
#include "runtime/executor.h"
#include "runtime/fault_set.h"
#include "runtime/registry.h"

namespace sbw {

// Builds every component of the deployment, or only those of process
// `only_process`. `faults`, if given, receives the run's fault set. For the
// whole deployment it also checks that every fault acts somewhere.
std::vector<ScheduledComponent> build_components(const Deployment& d, const ComponentRegistry& registry,
                                                 const std::string& out_dir, const std::string& only_process = "",
                                                 std::shared_ptr<const FaultSet>* faults = nullptr,
                                                 const std::map<std::string, std::string>& files = {});

// The components of a deployment (or of one of its processes), wired over
// `transport`, with their faults attached.
class RunGraph {
 public:
  RunGraph(const Deployment& d, const ComponentRegistry& registry, Transport& transport, const std::string& out_dir,
           const std::string& only_process = "", const std::map<std::string, RemoteProducer>& remote = {},
           const std::map<std::string, std::string>& files = {});
  Executor& executor() { return *executor_; }
  const Executor& executor() const { return *executor_; }
  // What the components contribute, and how often each fault acted on a delivery.
  RunResults results() const;

 private:
  std::shared_ptr<const FaultSet> faults_;
  std::unique_ptr<Executor> executor_;
};

}  // namespace sbw
