#pragma once
// Transport types by name (the deployment's `transport:`): how to create one
// for a process and what to clean up on a host after a run. The built-in
// ones are registered in components/builtin/builtin_transports.cc.

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "deployment/deployment.h"
#include "runtime/process_plan.h"
#include "runtime/transport.h"

namespace sbw {

struct TransportType {
  std::string name;
  std::string summary;
  bool connects_processes = false;  // can carry samples between processes (sbw launch)
  // The transport of one process (for one-process transports, `plan` names the only process).
  std::function<std::unique_ptr<Transport>(const Deployment&, const ProcessPlan&)> create;
  // After every process of a run on this host has ended: release host resources
  // the processes may have left (a killed process cannot). `whole_run`: every
  // process of the run ran on this host, so nothing of the run is still in use.
  std::function<void(const Deployment&, bool whole_run)> cleanup;
};

class TransportRegistry {
 public:
  void add(TransportType type);
  const TransportType* find(const std::string& name) const;
  std::vector<std::string> names() const;
  // The type of d.transport; throws ConfigError naming the known ones.
  const TransportType& of(const Deployment& d) const;

 private:
  std::map<std::string, TransportType> types_;
};

}  // namespace sbw
