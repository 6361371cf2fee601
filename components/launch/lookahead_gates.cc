#include "launch/lookahead_gates.h"

#include <deque>
#include <limits>

namespace sbw {
namespace {

constexpr int64_t kUnbounded = std::numeric_limits<int64_t>::max();

// Fewest delayed edges on a path from any component of `from` to each
// component (0-1 breadth-first search over producer -> reader edges).
std::map<std::string, int64_t> delays_from(
    const std::vector<std::string>& from,
    const std::map<std::string, std::vector<std::pair<std::string, int64_t>>>& edges) {
  std::map<std::string, int64_t> dist;
  std::deque<std::string> queue;
  for (const std::string& c : from) {
    dist[c] = 0;
    queue.push_back(c);
  }
  while (!queue.empty()) {
    const std::string c = queue.front();
    queue.pop_front();
    auto out = edges.find(c);
    if (out == edges.end()) continue;
    for (const auto& [to, delay] : out->second) {
      const int64_t via = dist[c] + delay;
      auto known = dist.find(to);
      if (known != dist.end() && known->second <= via) continue;
      dist[to] = via;
      if (delay == 0)
        queue.push_front(to);
      else
        queue.push_back(to);
    }
  }
  return dist;
}

}  // namespace

std::map<std::string, LookaheadGates> lookahead_gates(const Deployment& d, const DeploymentTopics& topics,
                                                      const std::set<std::string>& after_run) {
  std::map<std::string, std::string> process_of;
  std::map<std::string, std::vector<std::string>> members;
  for (const ComponentSpec& c : d.components) {
    process_of[c.name] = c.process;
    members[c.process].push_back(c.name);
  }
  // Component edges that bound a lag: producer -> reader, 0 same step, 1 delayed.
  std::map<std::string, std::vector<std::pair<std::string, int64_t>>> edges;
  // reads[P][Q]: a component of Q reads a topic a component of P produces.
  std::map<std::string, std::set<std::string>> read_by;
  for (const auto& [topic, producer] : topics.producer) {
    auto readers = topics.readers.find(topic);
    if (readers == topics.readers.end()) continue;
    for (const std::string& reader : readers->second) {
      read_by[process_of[producer.component]].insert(process_of[reader]);
      const int64_t reader_every = topics.every.count(reader) ? topics.every.at(reader) : 1;
      if (producer.every != 1 || reader_every != 1) continue;
      edges[producer.component].push_back({reader, topics.delay.at({topic, reader})});
    }
  }

  std::map<std::string, LookaheadGates> gates;
  std::vector<std::string> network;
  for (const std::string& p : d.processes())
    if (!after_run.count(p)) {
      network.push_back(p);
      gates[p];
    }
  for (const std::string& reader : network) {
    const std::map<std::string, int64_t> dist = delays_from(members[reader], edges);
    for (const std::string& writer : network) {
      if (writer == reader || !read_by[writer].count(reader)) continue;
      int64_t lag = kUnbounded;  // how far the writer can get ahead of the reader
      for (const std::string& c : members[writer]) {
        auto it = dist.find(c);
        if (it != dist.end()) lag = std::min(lag, it->second);
      }
      if (lag > d.dds.lookahead) {
        gates[writer].wait_for.push_back(reader);
        gates[reader].reports_progress = true;
      }
    }
  }
  return gates;
}

}  // namespace sbw
