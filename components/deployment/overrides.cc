#include "deployment/overrides.h"

#include <fmt/format.h>

#include "runtime/config.h"

namespace sbw {
namespace {

// One step of a path: a mapping key, or a list index.
struct PathStep {
  std::string key;
  bool is_index = false;
  std::size_t index = 0;
};

bool all_digits(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  return true;
}

[[noreturn]] void fail(const Override& o, const std::string& message) {
  throw ConfigError(o.origin() + ": " + message);
}

std::vector<PathStep> split_path(const Override& o) {
  std::vector<PathStep> steps;
  std::size_t i = 0;
  const std::string& p = o.path;
  while (i <= p.size()) {
    std::size_t end = p.find_first_of(".[", i);
    if (end == std::string::npos) end = p.size();
    const std::string key = p.substr(i, end - i);
    if (key.empty()) fail(o, fmt::format("empty key in path '{}'", p));
    steps.push_back({key, false, 0});
    i = end;
    while (i < p.size() && p[i] == '[') {
      const std::size_t close = p.find(']', i);
      const std::string number = close == std::string::npos ? "" : p.substr(i + 1, close - i - 1);
      if (!all_digits(number)) fail(o, fmt::format("bad list index in path '{}' (write name[0])", p));
      steps.push_back({number, true, std::stoul(number)});
      i = close + 1;
    }
    if (i >= p.size()) break;
    if (p[i] != '.') fail(o, fmt::format("bad path '{}' (expected '.' or '[' after ']')", p));
    ++i;
    if (i == p.size()) fail(o, fmt::format("empty key in path '{}'", p));
  }
  return steps;
}

std::string joined(const std::vector<PathStep>& steps, std::size_t n) {
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    if (steps[i].is_index) {
      s += "[" + steps[i].key + "]";
    } else {
      if (!s.empty()) s += ".";
      s += steps[i].key;
    }
  }
  return s;
}

}  // namespace

Override Override::parse(const std::string& assignment) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(
        fmt::format("--set {}: must be PATH=VALUE (for example components.plant.params.substeps=20)", assignment));
  Override o{assignment.substr(0, eq), assignment.substr(eq + 1)};
  split_path(o);  // checks the path
  return o;
}

std::string Override::origin() const { return label.empty() ? "--set " + path + "=" + value : label; }

Override set_seed(int64_t seed) { return {"seed", std::to_string(seed)}; }
Override set_duration(double seconds) { return {"duration", format_double(seconds)}; }
Override set_domain_id(int64_t domain_id) { return {"dds.domain_id", std::to_string(domain_id)}; }

std::shared_ptr<const OverrideOrigins> apply_overrides(YAML::Node& root, const Overrides& overrides) {
  auto origins = std::make_shared<OverrideOrigins>();
  for (const Override& o : overrides) {
    const std::vector<PathStep> steps = split_path(o);
    YAML::Node value;
    try {
      value = YAML::Load(o.value);
    } catch (const YAML::Exception& e) {
      fail(o, "the value is not valid YAML: " + e.msg);
    }
    // Walk to the parent of the last step, creating mappings on the way.
    // (reset() rebinds a handle; operator= would overwrite the node it holds.)
    YAML::Node node;
    node.reset(root);
    for (std::size_t i = 0; i < steps.size(); ++i) {
      const PathStep& s = steps[i];
      const bool last = i + 1 == steps.size();
      const std::string where = i == 0 ? std::string("the deployment") : joined(steps, i);
      if (node.IsSequence() && (s.is_index || all_digits(s.key))) {
        const std::size_t index = s.is_index ? s.index : std::stoul(s.key);
        if (index >= node.size())
          fail(o, fmt::format("{}: has {} entries, index {} is out of range", where, node.size(), index));
        if (last) {
          node[index] = value;
          origins->nodes.emplace_back(node[index], o.origin());
        } else {
          YAML::Node next = node[index];
          node.reset(next);
        }
        continue;
      }
      if (s.is_index) fail(o, fmt::format("{}: is not a list, cannot index it with [{}]", where, s.key));
      if (node.IsNull()) node = YAML::Node(YAML::NodeType::Map);  // an empty section (`params:`)
      if (!node.IsMap())
        fail(o, fmt::format("{}: is a {}, it has no key '{}'", where, node.IsScalar() ? "value" : "list", s.key));
      if (last) {
        node[s.key] = value;
        origins->nodes.emplace_back(node[s.key], o.origin());
      } else {
        if (!node[s.key].IsDefined()) {
          node[s.key] = YAML::Node(YAML::NodeType::Map);
          origins->nodes.emplace_back(node[s.key], o.origin());
        }
        YAML::Node next = node[s.key];
        node.reset(next);
      }
    }
  }
  return origins;
}

}  // namespace sbw
