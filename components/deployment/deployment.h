#pragma once
// A deployment file describes one run: seed, base period, duration, mode,
// transport and the components with their type, rate, topic remapping and
// parameters. See docs/deployment-format.md. Unknown keys are errors; every
// error names the file, line and key path.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "dds/dds_settings.h"
#include "runtime/config.h"
#include "runtime/faults.h"
#include "runtime/realtime.h"
#include "deployment/overrides.h"
#include "runtime/registry.h"

namespace sbw {

// A machine of a multi-host run; components are placed on hosts by name.
struct HostSpec {
  std::string name;
  std::string address;  // IPv4 the host's processes bind to and are reached at
};

struct ComponentSpec {
  std::string name;
  std::string type;
  std::string host;     // name of a HostSpec
  std::string process;  // distributed runs: the process it runs in (default: its own, named after it)
  int64_t every = 1;
  std::map<std::string, std::string> remap;  // port name -> topic
  RealtimePolicy realtime;                   // used in mode: realtime
  std::shared_ptr<ParamsBase> params;
  ConfigLocation where;
};

struct Deployment {
  std::string file;
  std::string name;
  std::string description;
  int64_t seed = 1;
  double period = 0.001;   // base period [s]
  double duration = 30.0;  // simulated time [s]
  std::string mode = "lockstep";
  std::string transport = "local";
  DdsSettings dds;
  std::vector<HostSpec> hosts;  // at least one ("localhost", 127.0.0.1 by default)
  std::vector<ComponentSpec> components;
  std::vector<FaultSpec> faults;  // `faults:`, in declaration order (runtime/faults.h)

  // Derived at load.
  int64_t period_ns = 0;
  int64_t steps = 0;
  std::string resolved_yaml;  // every value, defaults included; loads back to the same deployment
  uint64_t hash = 0;          // FNV-1a 64 of resolved_yaml: in every sample header
  // What is simulated, and nothing of how or where: seed, period, duration,
  // mode, the components (type, rate, wiring, parameters, real-time policy),
  // not the name, description, transport, dds settings, hosts or placement.
  // Campaigns key their runs by its hash; the same scenario has the same one
  // in one process and over DDS.
  std::string scenario_text;   // canonical "path=value" lines
  uint64_t scenario_hash = 0;  // FNV-1a 64 of scenario_text
  uint64_t run_id = 0;         // from hash and seed: the same run has the same id

  const ComponentSpec* find(const std::string& component) const;
  const HostSpec* find_host(const std::string& host) const;
  // Index of a component in `components`; -1 if absent.
  int index_of(const std::string& component) const;
  // Process names in order of first appearance; a process's index is its DDS participant id.
  std::vector<std::string> processes() const;
  int process_index(const std::string& process) const;
  std::vector<const ComponentSpec*> members(const std::string& process) const;
};

// `overrides` are applied to the file's YAML tree before it is parsed
// (deployment/overrides.h): errors in them name the override.
Deployment load_deployment(const std::string& path, const ComponentRegistry& registry, const Overrides& overrides = {});
Deployment parse_deployment(const std::string& yaml_text, const std::string& file_label,
                            const ComponentRegistry& registry, const Overrides& overrides = {});

// Whether a component of `d` pauses after a stall (realtime.pause_after_us > 0).
bool deployment_pauses(const Deployment& d);

// Seed of one component: independent streams per component name.
uint64_t component_seed(const Deployment& d, const std::string& component);

}  // namespace sbw
