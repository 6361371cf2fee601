#include "launch/process_planner.h"

#include <fmt/format.h>

#include <algorithm>

#include "launch/lookahead_gates.h"
#include "run/deployment_graph.h"

namespace sbw {

DeploymentTopics map_topics(const Deployment& d, const ComponentRegistry& registry) {
  return DeploymentGraph(d, registry).topics();
}

std::string process_of(const Deployment& d, const std::string& component_or_process, bool is_process) {
  if (!is_process) {
    if (const ComponentSpec* c = d.find(component_or_process)) return c->process;
    std::vector<std::string> names;
    for (const ComponentSpec& c : d.components) names.push_back(c.name);
    throw ConfigError(
        fmt::format("{}: no component '{}' (components: {})", d.file, component_or_process, fmt::join(names, ", ")));
  }
  if (d.process_index(component_or_process) < 0)
    throw ConfigError(fmt::format("{}: no process '{}' (processes: {})", d.file, component_or_process,
                                  fmt::join(d.processes(), ", ")));
  return component_or_process;
}

namespace {

// The processes another process reads from.
std::set<std::string> processes_read_elsewhere(const Deployment& d, const DeploymentTopics& topics) {
  std::map<std::string, std::string> process_of_component;
  for (const ComponentSpec& c : d.components) process_of_component[c.name] = c.process;
  std::set<std::string> read_elsewhere;
  for (const auto& [topic, producer] : topics.producer) {
    auto readers = topics.readers.find(topic);
    if (readers == topics.readers.end()) continue;
    const std::string& from = process_of_component[producer.component];
    for (const std::string& reader : readers->second)
      if (process_of_component[reader] != from) read_elsewhere.insert(from);
  }
  return read_elsewhere;
}

}  // namespace

std::set<std::string> after_run_processes(const Deployment& d, const DeploymentTopics& topics) {
  std::set<std::string> after;
  if (d.dds.observers != "after_run") return after;
  const std::set<std::string> read_elsewhere = processes_read_elsewhere(d, topics);
  for (const std::string& p : d.processes())
    if (!read_elsewhere.count(p)) after.insert(p);
  return after;
}

std::map<std::string, int> participant_ids(const Deployment& d, const DeploymentTopics& topics) {
  const std::set<std::string> read_elsewhere = processes_read_elsewhere(d, topics);
  std::map<std::string, int> ids;
  int next = 0;
  for (bool read : {true, false})
    for (const std::string& p : d.processes())
      if (read_elsewhere.count(p) == (read ? 1u : 0u)) ids[p] = next++;
  return ids;
}

ProcessAssignment plan_process(const Deployment& d, const ComponentRegistry& registry, const std::string& process) {
  return plan_process(d, map_topics(d, registry), process);
}

ProcessAssignment plan_process(const Deployment& d, const DeploymentTopics& topics, const std::string& process) {
  std::map<std::string, std::string> process_of_component;
  for (const ComponentSpec& c : d.components) process_of_component[c.name] = c.process;
  for (const std::string& topic : d.dds.wait_for_readers)
    if (!topics.producer.count(topic)) {
      std::vector<std::string> names;
      for (const auto& [t, _] : topics.producer) names.push_back(t);
      throw ConfigError(fmt::format("{}: dds.wait_for_readers: no component publishes topic '{}' (published: {})",
                                    d.file, topic, fmt::join(names, ", ")));
    }

  const std::set<std::string> after_run = after_run_processes(d, topics);
  const std::map<std::string, int> ids = participant_ids(d, topics);

  ProcessAssignment a;
  a.after_run = after_run.count(process) > 0;
  ProcessPlan& plan = a.plan;
  plan.self = process;
  plan.index = ids.at(process);
  plan.address = d.find_host(d.members(process).front()->host)->address;
  plan.run_id = d.run_id;
  plan.deployment_hash = d.hash;
  for (const std::string& p : d.processes())
    if (p != process && !after_run.count(p))
      plan.peers.push_back({p, d.find_host(d.members(p).front()->host)->address, ids.at(p)});
  for (const ComponentSpec* c : d.members(process)) a.components.push_back(c->name);
  if (!a.after_run) {
    const LookaheadGates gates = lookahead_gates(d, topics, after_run).at(process);
    plan.lookahead_peers = gates.wait_for;
    plan.reports_progress = gates.reports_progress;
  }

  auto has_route = [&plan](const std::string& topic) {
    for (const TopicRoute& r : plan.routes)
      if (r.topic == topic) return true;
    return false;
  };
  // Topics produced here: who elsewhere reads them.
  for (const auto& [topic, producer] : topics.producer) {
    if (process_of_component[producer.component] != process) continue;
    TopicRoute r{topic, producer.type, true, {}, "", ""};
    std::set<std::string> reader_processes;
    if (topics.readers.count(topic))
      for (const std::string& reader : topics.readers.at(topic))
        if (process_of_component[reader] != process) {
          if (after_run.count(process_of_component[reader])) {
            if (std::find(a.logged.begin(), a.logged.end(), topic) == a.logged.end()) a.logged.push_back(topic);
          } else {
            reader_processes.insert(process_of_component[reader]);
          }
        }
    r.remote_readers.assign(reader_processes.begin(), reader_processes.end());
    plan.routes.push_back(r);
  }
  // Topics read here and produced elsewhere (an optional input without any producer is not routed).
  for (const auto& [topic, readers] : topics.readers) {
    auto p = topics.producer.find(topic);
    if (p == topics.producer.end() || process_of_component[p->second.component] == process || has_route(topic))
      continue;
    bool read_here = false;
    for (const std::string& reader : readers) read_here |= process_of_component[reader] == process;
    if (!read_here) continue;
    plan.routes.push_back(
        {topic, p->second.type, false, {}, p->second.component, process_of_component[p->second.component]});
    a.remote[topic] = {p->second.component, p->second.every};
  }
  return a;
}

}  // namespace sbw
