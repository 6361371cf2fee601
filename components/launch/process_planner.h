#pragma once
// Planning a distributed run: which process runs which components, who
// produces and reads each topic, and what one process must send and receive
// (runtime/process_plan.h). Nothing here talks to a network.

#include <map>
#include <set>
#include <string>
#include <vector>

#include "deployment/deployment.h"
#include "run/deployment_graph.h"
#include "runtime/graph.h"
#include "runtime/process_plan.h"
#include "runtime/registry.h"

namespace sbw {

// Who produces and who reads each topic (run/deployment_graph.h): a graph
// built for it. A caller with a graph already takes its topics().
DeploymentTopics map_topics(const Deployment& d, const ComponentRegistry& registry);

// The process a component runs in (`is_process`: the name is a process).
// Throws ConfigError naming the known ones.
std::string process_of(const Deployment& d, const std::string& component_or_process, bool is_process);

// dds.observers: after_run - the processes that run on the others' logs once
// the run is over: those no other process reads from (the recorder's,
// typically). Empty with observers: live.
std::set<std::string> after_run_processes(const Deployment& d, const DeploymentTopics& topics);

// The DDS participant id of every process (its ports on the domain,
// dds/rtps_ports.h): first the processes another process reads from,
// then those no other process reads (observers: the recorder, a logger),
// each group in the deployment's order of processes. Why: Cyclone DDS sends
// a sample to its readers' unicast locators in the order of their ports,
// and on loopback each send runs that reader's receive side in the
// sender's system call, so a reader that nothing waits for, ahead of one
// the loop waits for, delays the loop (docs/benchmarks/distributed-experiments.md,
// "Participant ids").
std::map<std::string, int> participant_ids(const Deployment& d, const DeploymentTopics& topics);

struct ProcessAssignment {
  ProcessPlan plan;
  std::map<std::string, RemoteProducer> remote;  // topics this process reads from other processes
  std::vector<std::string> components;           // its components, in deployment order
  // dds.observers: after_run. This process runs after the run, on the logs;
  // or it is on the network, and logs `logged` (its topics that an after-run
  // process reads). After-run processes are neither its peers nor its readers.
  bool after_run = false;
  std::vector<std::string> logged;
};

// The plan of process `process`: its peers and the routes of its topics.
ProcessAssignment plan_process(const Deployment& d, const DeploymentTopics& topics, const std::string& process);
// The same, from a graph built for it.
ProcessAssignment plan_process(const Deployment& d, const ComponentRegistry& registry, const std::string& process);

}  // namespace sbw
