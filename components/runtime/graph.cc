#include "runtime/graph.h"

#include <fmt/format.h>

#include <algorithm>
#include <functional>

#include "runtime/config.h"

namespace sbw {
namespace {

struct Producer {
  std::size_t node;
  OutputPortBase* port;
};

// Finds one cycle among same-step edges (adjacency: producer -> consumers)
// restricted to `remaining` nodes; returns the nodes on it, closed.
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

// The producers by topic, each input's producer, and the execution order;
// throws ConfigError as documented for wire_graph().
struct WiredGraph {
  std::vector<std::vector<WiredInput>> inputs;  // per component
  std::vector<std::size_t> order;               // indices into the components
};

WiredGraph wire(const std::vector<ScheduledComponent>& components,
                const std::map<std::string, RemoteProducer>& remote) {
  const std::size_t n = components.size();
  std::map<std::string, Producer> producers;
  for (std::size_t i = 0; i < n; ++i) {
    Component& c = *components[i].component;
    if (components[i].every < 1) throw ConfigError(fmt::format("component '{}': every must be >= 1", c.name()));
    for (OutputPortBase* out : c.outputs()) {
      auto [it, fresh] = producers.emplace(out->topic(), Producer{i, out});
      if (!fresh) {
        const Component& other = *components[it->second.node].component;
        throw WiringError(c.name(),
                          fmt::format("topic '{}' is published twice: by output '{}' of '{}' and output '{}' of '{}'",
                                      out->topic(), it->second.port->name(), other.name(), out->name(), c.name()));
      }
    }
  }

  // Same-step dependency graph and the producer rate of each input.
  WiredGraph w;
  std::vector<std::vector<std::size_t>> consumers(n);
  std::vector<int> pending(n, 0);
  std::vector<std::vector<WiredInput>>& inputs = w.inputs;
  inputs.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    Component& c = *components[i].component;
    for (InputPortBase* in : c.inputs()) {
      auto it = producers.find(in->topic());
      if (it == producers.end()) {
        auto r = remote.find(in->topic());
        if (r != remote.end()) {
          inputs[i].push_back(WiredInput{in, r->second.every, r->second.component});
          continue;
        }
        if (in->optional()) continue;  // keeps its initial value
        throw WiringError(c.name(),
                          fmt::format("input '{}' of component '{}' reads topic '{}', which no component publishes",
                                      in->name(), c.name(), in->topic()));
      }
      const Producer& p = it->second;
      const Component& pc = *components[p.node].component;
      if (!p.port->type().same_as(in->type()))
        throw WiringError(
            c.name(),
            fmt::format("type mismatch on topic '{}': output '{}' of '{}' publishes {}, input '{}' of '{}' expects {}",
                        in->topic(), p.port->name(), pc.name(), p.port->type().name(), in->name(), c.name(),
                        in->type().name()));
      inputs[i].push_back(WiredInput{in, components[p.node].every, pc.name()});
      if (in->delay() == Delay::kSameStep) {
        consumers[p.node].push_back(i);
        ++pending[i];
      }
    }
  }

  // Kahn's algorithm, stable: among ready components, declaration order.
  std::vector<std::size_t>& order = w.order;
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
      throw ConfigError(
          fmt::format("same-step cycle: {} (make one of these inputs delayed)", fmt::join(names, " -> ")));
    }
  }

  return w;
}

}  // namespace

std::vector<std::string> execution_order(const std::vector<ScheduledComponent>& components,
                                         const std::map<std::string, RemoteProducer>& remote) {
  std::vector<std::string> names;
  for (std::size_t i : wire(components, remote).order) names.push_back(components[i].component->name());
  return names;
}

std::vector<GraphNode> wire_graph(std::vector<ScheduledComponent> components, Transport& transport,
                                  const RunIdentity& identity, const std::map<std::string, RemoteProducer>& remote) {
  WiredGraph w = wire(components, remote);
  std::vector<std::vector<WiredInput>>& inputs = w.inputs;
  const std::vector<std::size_t>& order = w.order;
  std::vector<GraphNode> nodes;
  for (std::size_t i : order) {
    Component& c = *components[i].component;
    for (OutputPortBase* out : c.outputs())
      out->bind(transport.open_channel(out->topic(), out->type()), identity.run_id, c.name(), identity.deployment_hash);
    for (WiredInput& in : inputs[i]) in.port->bind(transport.open_channel(in.port->topic(), in.port->type()));
    c.seal();
    if (c.idle() && !c.outputs().empty())
      throw std::logic_error(fmt::format("component '{}' is idle but has outputs: its readers would starve", c.name()));
    const bool idle = c.idle();
    nodes.push_back(GraphNode{std::move(components[i]), std::move(inputs[i]), idle});
  }
  return nodes;
}

}  // namespace sbw
