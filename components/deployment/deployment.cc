#include "deployment/deployment.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "runtime/config_file.h"
#include "runtime/hashing.h"

namespace sbw {
namespace {

constexpr std::size_t kMaxNameLength = 31;  // SampleHeader.producer is string<31>

// The top-level keys, visited in the order they are written back.
struct TopLevel {
  std::string name = "unnamed";
  std::string description;
  int64_t seed = 1;
  double period = 0.001;
  double duration = 30.0;
  std::string mode = "lockstep";
  std::string transport = "local";
  DdsSettings dds;

  template <class V>
  void visit(V& v) {
    v("name", name);
    v("description", description);
    v("seed", seed, at_least(0));
    v("period", period, positive());
    v("duration", duration, positive());
    v("mode", mode, one_of({"lockstep", "realtime"}));
    v("transport", transport, one_of({"local", "dds"}));
    v("dds", dds);
  }
};

bool valid_name(const std::string& s) {
  if (s.empty() || s.size() > kMaxNameLength) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

// `realtime:` of a component: its overrun policy and stale-input limit.
struct RealtimeSection {
  RealtimePolicy::Overrun overrun = RealtimePolicy::Overrun::kPublish;
  int64_t stale_limit = 50;
  int64_t priority = 0;
  std::vector<int64_t> cpus;
  bool lock_memory = false;
  bool required = false;
  int64_t offset_us = 0;
  int64_t delayed_wait_us = 0;
  RealtimePolicy::Wake wake = RealtimePolicy::Wake::kInput;
  int64_t cpu_dma_latency_us = -1;
  int64_t pause_after_us = 0;
  template <class V>
  void visit(V& v) {
    v("overrun", overrun);
    v("stale_limit", stale_limit, at_least(1));
    // Written out only when set: deployments without scheduling keep their hash.
    const bool writing = std::is_same_v<V, ParamWriter>;
    if (!writing || priority != 0) v("priority", priority, int_between(0, 99));
    if (!writing || !cpus.empty()) v("cpus", cpus, cpu_list());
    if (!writing || lock_memory) v("lock_memory", lock_memory);
    if (!writing || required) v("required", required);
    if (!writing || offset_us != 0) v("offset_us", offset_us, int_between(0, 1000000));
    if (!writing || delayed_wait_us != 0) v("delayed_wait_us", delayed_wait_us, int_between(0, 1000000));
    if (!writing || wake != RealtimePolicy::Wake::kInput) v("wake", wake);
    if (!writing || cpu_dma_latency_us != -1) v("cpu_dma_latency_us", cpu_dma_latency_us, int_between(-1, 2000000000));
    if (!writing || pause_after_us != 0) v("pause_after_us", pause_after_us, int_between(0, 60000000));
  }
  static Check<std::vector<int64_t>> cpu_list() {
    return [](const std::vector<int64_t>& cpus) {
      for (int64_t c : cpus)
        if (c < 0 || c > 1023) return fmt::format("CPU numbers must be in [0, 1023], got {}", c);
      return std::string();
    };
  }
  RealtimePolicy policy() const {
    RealtimePolicy p;
    p.overrun = overrun;
    p.stale_limit = stale_limit;
    p.priority = priority;
    p.cpus = cpus;
    p.lock_memory = lock_memory;
    p.required = required;
    p.offset_us = offset_us;
    p.delayed_wait_us = delayed_wait_us;
    p.wake = wake;
    p.cpu_dma_latency_us = cpu_dma_latency_us;
    p.pause_after_us = pause_after_us;
    return p;
  }
  static RealtimeSection of(const RealtimePolicy& p) {
    RealtimeSection s;
    s.overrun = p.overrun;
    s.stale_limit = p.stale_limit;
    s.priority = p.priority;
    s.cpus = p.cpus;
    s.lock_memory = p.lock_memory;
    s.required = p.required;
    s.offset_us = p.offset_us;
    s.delayed_wait_us = p.delayed_wait_us;
    s.wake = p.wake;
    s.cpu_dma_latency_us = p.cpu_dma_latency_us;
    s.pause_after_us = p.pause_after_us;
    return s;
  }
};

ComponentSpec parse_component(const std::string& name, const YAML::Node& node, const ConfigLocation& at,
                              const ComponentRegistry& registry) {
  if (!valid_name(name))
    throw_config_error(at, fmt::format("component name must be 1-{} characters of [A-Za-z0-9_-]", kMaxNameLength));
  if (!node.IsMap()) throw_config_error(at, "must be a mapping with at least 'type'");
  ComponentSpec spec;
  spec.name = name;
  spec.where = at;
  std::set<std::string> known = {"type", "every", "host", "process", "realtime", "remap", "params"};
  for (auto it = node.begin(); it != node.end(); ++it) {
    std::string key = it->first.as<std::string>();
    if (!known.count(key))
      throw_config_error(at.child(key, it->second, it->first),
                         "unknown key (known keys here: every, host, params, process, realtime, remap, type)");
  }
  if (YAML::Node host = node["host"]; host.IsDefined()) {
    if (!host.IsScalar()) throw_config_error(at.child("host", host), "must be a host name");
    spec.host = host.Scalar();
  }
  spec.process = name;
  if (YAML::Node process = node["process"]; process.IsDefined()) {
    if (!process.IsScalar() || !valid_name(process.Scalar()))
      throw_config_error(at.child("process", process),
                         fmt::format("must be a process name of 1-{} characters of [A-Za-z0-9_-]", kMaxNameLength));
    spec.process = process.Scalar();
  }
  YAML::Node type = node["type"];
  if (!type.IsDefined() || !type.IsScalar()) throw_config_error(at, "missing 'type' (a component type name)");
  spec.type = type.Scalar();
  const ComponentType* ct = registry.find(spec.type);
  if (ct == nullptr)
    throw_config_error(at.child("type", type), fmt::format("unknown component type '{}' (known types: {})", spec.type,
                                                           fmt::join(registry.names(), ", ")));
  if (YAML::Node every = node["every"]; every.IsDefined()) {
    ParamReader r(node, at);
    r("every", spec.every, at_least(1));
  }
  if (YAML::Node remap = node["remap"]; remap.IsDefined() && !remap.IsNull()) {
    ConfigLocation rat = at.child("remap", remap);
    if (!remap.IsMap()) throw_config_error(rat, "must be a mapping of port name to topic name");
    for (auto it = remap.begin(); it != remap.end(); ++it) {
      std::string port = it->first.as<std::string>();
      if (!it->second.IsScalar()) throw_config_error(rat.child(port, it->second), "must be a topic name");
      spec.remap[port] = it->second.Scalar();
    }
  }
  if (YAML::Node rt = node["realtime"]; rt.IsDefined()) {
    RealtimeSection section;
    ParamReader r(rt, at.child("realtime", rt));
    section.visit(r);
    r.finish();
    spec.realtime = section.policy();
  }
  YAML::Node params = node["params"];
  ParamReader reader(params, at.child("params", params.IsDefined() ? params : node));
  spec.params = ct->parse(reader);
  return spec;
}

struct HostAddress {
  std::string address;
  template <class V>
  void visit(V& v) {
    v("address", address);
  }
};

std::vector<HostSpec> parse_hosts(const YAML::Node& hosts, const ConfigLocation& root) {
  std::vector<HostSpec> out;
  if (!hosts.IsDefined() || hosts.IsNull()) return {HostSpec{"localhost", "127.0.0.1"}};
  ConfigLocation hat = root.child("hosts", hosts);
  if (!hosts.IsMap() || hosts.size() == 0) throw_config_error(hat, "must be a mapping of host name to {address: IPv4}");
  for (auto it = hosts.begin(); it != hosts.end(); ++it) {
    HostSpec h;
    h.name = it->first.as<std::string>();
    ConfigLocation at = hat.child(h.name, it->second, it->first);
    if (!valid_name(h.name)) throw_config_error(at, "host name must be 1-31 characters of [A-Za-z0-9_-]");
    HostAddress a;
    ParamReader r(it->second, at);
    a.visit(r);
    r.finish();
    int parts[4];
    char tail = 0;
    if (std::sscanf(a.address.c_str(), "%d.%d.%d.%d%c", &parts[0], &parts[1], &parts[2], &parts[3], &tail) != 4 ||
        parts[0] < 0 || parts[0] > 255 || parts[1] < 0 || parts[1] > 255 || parts[2] < 0 || parts[2] > 255 ||
        parts[3] < 0 || parts[3] > 255)
      throw_config_error(at, fmt::format("address must be an IPv4 address, got '{}'", a.address));
    h.address = a.address;
    out.push_back(h);
  }
  return out;
}

// One `faults:` entry: kind, target, schedule, params, consumers.
FaultSpec parse_fault(const std::string& name, const YAML::Node& node, const ConfigLocation& at,
                      const ComponentRegistry& registry) {
  if (!valid_name(name))
    throw_config_error(at, fmt::format("fault name must be 1-{} characters of [A-Za-z0-9_-]", kMaxNameLength));
  if (!node.IsMap()) throw_config_error(at, "must be a mapping with kind, target and schedule");
  const std::set<std::string> known = {"kind", "target", "schedule", "params", "consumers"};
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string key = it->first.as<std::string>();
    if (!known.count(key))
      throw_config_error(at.child(key, it->second, it->first),
                         "unknown key (known keys here: consumers, kind, params, schedule, target)");
  }
  FaultSpec f;
  f.name = name;
  f.where = at;
  auto required_scalar = [&](const char* key, ConfigLocation& loc) {
    const YAML::Node n = node[key];
    loc = at.child(key, n.IsDefined() ? n : node);
    if (!n.IsDefined()) throw_config_error(at, fmt::format("missing '{}'", key));
    if (!n.IsScalar()) throw_config_error(loc, "must be a name");
    return n.Scalar();
  };
  f.kind = required_scalar("kind", f.kind_at);
  f.target = required_scalar("target", f.target_at);
  const FaultKindType* kind = registry.find_fault_kind(f.kind);
  if (kind == nullptr)
    throw_config_error(f.kind_at, fmt::format("unknown fault kind '{}' (known kinds: {})", f.kind,
                                              fmt::join(registry.fault_kind_names(), ", ")));
  const YAML::Node schedule = node["schedule"];
  if (!schedule.IsDefined()) throw_config_error(at, "missing 'schedule' (once, periodic, random or ramp)");
  f.schedule_at = at.child("schedule", schedule);
  f.schedule = ScheduleSpec::parse(schedule, f.schedule_at);
  const YAML::Node params = node["params"];
  ParamReader reader(params, at.child("params", params.IsDefined() ? params : node));
  f.params = kind->parse(reader);
  const YAML::Node consumers = node["consumers"];
  f.consumers_at = at.child("consumers", consumers.IsDefined() ? consumers : node);
  if (consumers.IsDefined() && !consumers.IsNull()) {
    if (kind->category != FaultCategory::kSensor && kind->category != FaultCategory::kCommunication)
      throw_config_error(f.consumers_at, "only sensor and communication faults act on consumers");
    if (!consumers.IsSequence()) throw_config_error(f.consumers_at, "must be a list of component names");
    for (std::size_t i = 0; i < consumers.size(); ++i) {
      if (!consumers[i].IsScalar())
        throw_config_error(f.consumers_at.item(i, consumers[i]), "must be a component name");
      f.consumers.push_back(consumers[i].Scalar());
    }
  }
  return f;
}

void emit_faults(YAML::Emitter& out, const std::vector<FaultSpec>& faults) {
  if (faults.empty()) return;
  out << YAML::Key << "faults" << YAML::Value << YAML::BeginMap;
  for (const FaultSpec& f : faults) {
    out << YAML::Key << f.name << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "kind" << YAML::Value << f.kind;
    out << YAML::Key << "target" << YAML::Value << f.target;
    out << YAML::Key << "schedule" << YAML::Value << YAML::Flow << YAML::BeginMap;
    ParamWriter sw(out);
    f.schedule.write(sw);
    out << YAML::EndMap;
    out << YAML::Key << "params" << YAML::Value << YAML::Flow << YAML::BeginMap;
    ParamWriter pw(out);
    f.params->write(pw);
    out << YAML::EndMap;
    if (!f.consumers.empty()) out << YAML::Key << "consumers" << YAML::Value << YAML::Flow << f.consumers;
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
}

// A path written in a deployment file is relative to the file's directory
// (a file label that is not a path, such as a campaign's, leaves it relative
// to the working directory).
std::string relative_to_file(const std::string& file_label, const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty() || fs::path(path).is_absolute()) return path;
  std::error_code ec;
  const fs::path base = fs::path(file_label).parent_path();
  return fs::absolute(base / path, ec).lexically_normal().string();
}

std::string emit_resolved(const TopLevel& top, const std::vector<HostSpec>& hosts,
                          const std::vector<ComponentSpec>& components, const std::vector<FaultSpec>& faults) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  ParamWriter w(out);
  const_cast<TopLevel&>(top).visit(w);
  out << YAML::Key << "hosts" << YAML::Value << YAML::BeginMap;
  for (const HostSpec& h : hosts)
    out << YAML::Key << h.name << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "address" << YAML::Value
        << h.address << YAML::EndMap;
  out << YAML::EndMap;
  out << YAML::Key << "components" << YAML::Value << YAML::BeginMap;
  for (const ComponentSpec& c : components) {
    out << YAML::Key << c.name << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "type" << YAML::Value << c.type;
    out << YAML::Key << "host" << YAML::Value << c.host;
    out << YAML::Key << "process" << YAML::Value << c.process;
    out << YAML::Key << "every" << YAML::Value << c.every;
    {
      RealtimeSection rt = RealtimeSection::of(c.realtime);
      out << YAML::Key << "realtime" << YAML::Value << YAML::Flow << YAML::BeginMap;
      ParamWriter rw(out);
      rt.visit(rw);
      out << YAML::EndMap;
    }
    if (!c.remap.empty()) {
      out << YAML::Key << "remap" << YAML::Value << YAML::BeginMap;
      for (const auto& [port, topic] : c.remap) out << YAML::Key << port << YAML::Value << topic;
      out << YAML::EndMap;
    }
    out << YAML::Key << "params" << YAML::Value << YAML::BeginMap;
    ParamWriter pw(out);
    c.params->write(pw);
    out << YAML::EndMap;
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  emit_faults(out, faults);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

// What is simulated, as canonical "path=value" lines: seed, period, duration,
// mode and the components without their placement (host, process, and where
// and how their threads run: realtime priority, cpus, lock_memory, required,
// cpu_dma_latency_us - the scheduling, not what a step does with what it gets;
// and pause_after_us, which moves the releases of the run's clock, as a
// placement on a stalling host calls for, not what a step computes).
std::string scenario_text(const TopLevel& top, const std::vector<ComponentSpec>& components,
                          const std::vector<FaultSpec>& faults) {
  std::string text;
  ParamWriter w(text, "");
  w("seed", top.seed);
  w("period", top.period);
  w("duration", top.duration);
  w("mode", top.mode);
  for (const ComponentSpec& c : components) {
    ParamWriter cw(text, "components." + c.name);
    cw("type", c.type);
    cw("every", c.every);
    RealtimeSection rt = RealtimeSection::of(c.realtime);
    const RealtimeSection unscheduled;
    rt.priority = unscheduled.priority;
    rt.cpus = unscheduled.cpus;
    rt.lock_memory = unscheduled.lock_memory;
    rt.required = unscheduled.required;
    rt.cpu_dma_latency_us = unscheduled.cpu_dma_latency_us;
    rt.pause_after_us = unscheduled.pause_after_us;
    cw("realtime", rt);
    for (const auto& [port, topic] : c.remap) cw(("remap." + port).c_str(), topic);
    ParamWriter pw(text, "components." + c.name + ".params");
    c.params->write(pw);
  }
  for (const FaultSpec& f : faults) {
    ParamWriter fw(text, "faults." + f.name);
    fw("kind", f.kind);
    fw("target", f.target);
    fw("consumers", f.consumers);
    ParamWriter sw(text, "faults." + f.name + ".schedule");
    f.schedule.write(sw);
    ParamWriter pw(text, "faults." + f.name + ".params");
    f.params->write(pw);
  }
  return text;
}

}  // namespace

const ComponentSpec* Deployment::find(const std::string& component) const {
  for (const ComponentSpec& c : components)
    if (c.name == component) return &c;
  return nullptr;
}

namespace {

// The top-level keys into the deployment; the security directory made
// absolute, so that the resolved deployment (which the processes of a launch
// load from the output directory) names the same files.
Deployment from_top_level(TopLevel& top, const std::string& file_label) {
  Deployment d;
  d.file = file_label;
  d.name = top.name;
  d.description = top.description;
  d.seed = top.seed;
  d.period = top.period;
  d.duration = top.duration;
  d.mode = top.mode;
  d.transport = top.transport;
  top.dds.security.directory = relative_to_file(file_label, top.dds.security.directory);
  d.dds = top.dds;
  d.dds.security.resolved_directory = top.dds.security.directory;
  return d;
}

// Time is integer nanoseconds; the duration must be a whole number of
// periods, and at most 10^8 steps (27.8 h at 1 kHz: a typo like 1e12 must
// not run for years).
void set_period_and_steps(Deployment& d, const YAML::Node& doc, const ConfigLocation& root) {
  const double period_ns = d.period * 1e9;
  d.period_ns = std::llround(period_ns);
  if (d.period_ns < 1 || std::fabs(period_ns - static_cast<double>(d.period_ns)) > 1e-3)
    throw_config_error(root.child("period", doc["period"]),
                       fmt::format("must be a whole number of nanoseconds, got {} s", d.period));
  const double steps = d.duration / d.period;
  d.steps = std::llround(steps);
  constexpr double kMaxSteps = 1e8;
  if (!(steps <= kMaxSteps))
    throw_config_error(root.child("duration", doc["duration"]),
                       fmt::format("{} s at a period of {} s is {:.3g} steps, more than the {:.0e} a run may have",
                                   d.duration, d.period, steps, kMaxSteps));
  if (d.steps < 1 || std::fabs(steps - static_cast<double>(d.steps)) > 1e-6)
    throw_config_error(root.child("duration", doc["duration"]),
                       fmt::format("must be a whole number of periods ({} s), got {} s", d.period, d.duration));
}

// A component's placement and real-time settings against the others' and the period.
void check_component(const Deployment& d, const ComponentSpec& spec, const YAML::Node& node, const ConfigLocation& at) {
  if (d.find_host(spec.host) == nullptr) {
    std::vector<std::string> names;
    for (const HostSpec& h : d.hosts) names.push_back(h.name);
    throw_config_error(at.child("host", node["host"]),
                       fmt::format("unknown host '{}' (hosts: {})", spec.host, fmt::join(names, ", ")));
  }
  if (d.find(spec.name) != nullptr) throw_config_error(spec.where, "component defined twice");
  for (const ComponentSpec& other : d.components)
    if (other.process == spec.process && other.host != spec.host)
      throw_config_error(spec.where, fmt::format("process '{}' cannot span hosts: '{}' is on '{}', '{}' on '{}'",
                                                 spec.process, other.name, other.host, spec.name, spec.host));
  for (const auto& [key, us] : {std::pair<const char*, int64_t>{"offset_us", spec.realtime.offset_us},
                                {"delayed_wait_us", spec.realtime.delayed_wait_us}})
    if (static_cast<double>(us) >= d.period * 1e6)
      throw_config_error(spec.where, fmt::format("realtime.{}: must be less than the period ({} us), got {}", key,
                                                 d.period * 1e6, us));
  if (spec.realtime.pause_after_us != 0 && static_cast<double>(spec.realtime.pause_after_us) < 2 * d.period * 1e6)
    throw_config_error(spec.where, fmt::format("realtime.pause_after_us: must be 0 (never) or at least two periods "
                                               "({} us), got {}",
                                               2 * d.period * 1e6, spec.realtime.pause_after_us));
}

void parse_components(Deployment& d, const YAML::Node& doc, const ConfigLocation& root,
                      const ComponentRegistry& registry) {
  YAML::Node comps = doc["components"];
  ConfigLocation cat = root.child("components", comps);
  if (!comps.IsDefined() || comps.IsNull()) throw_config_error(root, "missing 'components'");
  if (!comps.IsMap()) throw_config_error(cat, "must be a mapping of component name to its description");
  std::vector<std::string> in_file;
  for (auto it = comps.begin(); it != comps.end(); ++it) {
    const ConfigLocation at = cat.child(it->first.as<std::string>(), it->second, it->first);
    if (at.origin.empty() || (it->second.IsMap() && it->second["type"])) in_file.push_back(it->first.as<std::string>());
  }
  for (auto it = comps.begin(); it != comps.end(); ++it) {
    std::string name = it->first.as<std::string>();
    const ConfigLocation spec_at = cat.child(name, it->second, it->first);
    // An override of a component the file does not have (a typo): not a new component without a type.
    if (!spec_at.origin.empty() && !(it->second.IsMap() && it->second["type"]))
      throw_config_error(spec_at,
                         fmt::format("unknown component '{}' (components: {})", name, fmt::join(in_file, ", ")));
    ComponentSpec spec = parse_component(name, it->second, spec_at, registry);
    if (spec.host.empty()) spec.host = d.hosts.front().name;
    check_component(d, spec, it->second, spec_at);
    d.components.push_back(std::move(spec));
  }
}

// A pause moves the releases of every process through a file in the run's
// directory on this host (launch/pause_clock.h): in real time all of them
// must be here (lockstep has no releases to move).
void check_pauses_on_one_host(const Deployment& d) {
  const auto pauses = std::find_if(d.components.begin(), d.components.end(),
                                   [](const ComponentSpec& c) { return c.realtime.pause_after_us != 0; });
  if (d.mode != "realtime" || pauses == d.components.end()) return;
  for (const ComponentSpec& other : d.components)
    if (other.host != pauses->host)
      throw_config_error(pauses->where,
                         fmt::format("realtime.pause_after_us: every process must be on one host (the pause is shared "
                                     "through the run's directory), but '{}' is on '{}' and '{}' on '{}'; set it to 0 "
                                     "to run across hosts",
                                     pauses->name, pauses->host, other.name, other.host));
}

void parse_faults(Deployment& d, const YAML::Node& doc, const ConfigLocation& root, const ComponentRegistry& registry) {
  YAML::Node faults = doc["faults"];
  if (!faults.IsDefined() || faults.IsNull()) return;
  const ConfigLocation fat = root.child("faults", faults);
  if (!faults.IsMap()) throw_config_error(fat, "must be a mapping of fault name to its description");
  for (auto it = faults.begin(); it != faults.end(); ++it) {
    const std::string name = it->first.as<std::string>();
    d.faults.push_back(parse_fault(name, it->second, fat.child(name, it->second, it->first), registry));
  }
}

// The processes named to use the other DDS implementation exist, once; DDS Security is Fast DDS's only.
void check_dds_processes(const Deployment& d, const YAML::Node& doc, const ConfigLocation& root) {
  const YAML::Node dds_node = doc["dds"];
  const ConfigLocation dat = root.child("dds", dds_node);
  std::set<std::string> named;
  const std::pair<const char*, const std::vector<std::string>*> lists[] = {
      {"fastdds_processes", &d.dds.fastdds_processes}, {"cyclonedds_processes", &d.dds.cyclonedds_processes}};
  for (const auto& [key, list] : lists) {
    for (const std::string& p : *list) {
      const ConfigLocation at = dat.child(key, dds_node.IsMap() ? dds_node[key] : YAML::Node());
      if (d.process_index(p) < 0)
        throw_config_error(at, fmt::format("no process '{}' (processes: {})", p, fmt::join(d.processes(), ", ")));
      if (!named.insert(p).second) throw_config_error(at, fmt::format("process '{}' is named twice", p));
    }
  }
  if (d.dds.security.enabled)
    for (const std::string& p : d.processes())
      if (d.dds.implementation_of(p) == "cyclonedds")
        throw_config_error(dat, fmt::format("dds.security is available with Fast DDS only, and process '{}' "
                                            "uses Cyclone DDS (dds.implementation / dds.cyclonedds_processes)",
                                            p));
}

// The resolved deployment and the hashes of its identity. The deployment
// hash leaves out where the security files are (made absolute at load): one
// deployment checked out at two paths - two hosts of one run - must agree on
// it, or each rejects the other's samples as another deployment's.
void set_identity(Deployment& d, const TopLevel& top) {
  d.resolved_yaml = emit_resolved(top, d.hosts, d.components, d.faults);
  TopLevel hashed = top;
  hashed.dds.security.directory = "-";
  d.hash = fnv1a64(emit_resolved(hashed, d.hosts, d.components, d.faults));
  d.scenario_text = scenario_text(top, d.components, d.faults);
  d.scenario_hash = fnv1a64(d.scenario_text);
  d.run_id = mix64(d.hash ^ static_cast<uint64_t>(d.seed));
}

}  // namespace

Deployment parse_deployment(const std::string& yaml_text, const std::string& file_label,
                            const ComponentRegistry& registry, const Overrides& overrides) {
  ConfigLocation root;
  root.file = file_label;
  YAML::Node doc = load_config_yaml(yaml_text, root);
  if (!doc.IsMap()) throw_config_error(root, "a deployment file must be a YAML mapping");
  root.overrides = apply_overrides(doc, overrides);

  TopLevel top;
  ParamReader reader(doc, root);
  top.visit(reader);
  reader.mark_used("components");
  reader.mark_used("hosts");
  reader.mark_used("faults");
  reader.finish();

  Deployment d = from_top_level(top, file_label);
  d.hosts = parse_hosts(doc["hosts"], root);
  set_period_and_steps(d, doc, root);
  parse_components(d, doc, root, registry);
  check_pauses_on_one_host(d);
  parse_faults(d, doc, root, registry);
  check_dds_processes(d, doc, root);
  set_identity(d, top);
  return d;
}

Deployment load_deployment(const std::string& path, const ComponentRegistry& registry, const Overrides& overrides) {
  return parse_deployment(read_config_file(path, "deployment file"), path, registry, overrides);
}

const HostSpec* Deployment::find_host(const std::string& host) const {
  for (const HostSpec& h : hosts)
    if (h.name == host) return &h;
  return nullptr;
}

int Deployment::index_of(const std::string& component) const {
  for (std::size_t i = 0; i < components.size(); ++i)
    if (components[i].name == component) return static_cast<int>(i);
  return -1;
}

std::vector<std::string> Deployment::processes() const {
  std::vector<std::string> out;
  for (const ComponentSpec& c : components)
    if (std::find(out.begin(), out.end(), c.process) == out.end()) out.push_back(c.process);
  return out;
}

int Deployment::process_index(const std::string& process) const {
  const std::vector<std::string> all = processes();
  auto it = std::find(all.begin(), all.end(), process);
  return it == all.end() ? -1 : static_cast<int>(it - all.begin());
}

std::vector<const ComponentSpec*> Deployment::members(const std::string& process) const {
  std::vector<const ComponentSpec*> out;
  for (const ComponentSpec& c : components)
    if (c.process == process) out.push_back(&c);
  return out;
}

bool deployment_pauses(const Deployment& d) {
  for (const ComponentSpec& c : d.components)
    if (c.realtime.pause_after_us > 0) return true;
  return false;
}

uint64_t component_seed(const Deployment& d, const std::string& component) {
  return mix64(static_cast<uint64_t>(d.seed) ^ fnv1a64(component));
}

}  // namespace sbw
