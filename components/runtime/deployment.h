#pragma once
// A deployment file describes one run: seed, base period, duration, mode,
// transport and the components with their type, rate, topic remapping and
// parameters. See docs/deployment-format.md. Unknown keys are errors; every
// error names the file, line and key path.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "runtime/config.h"
#include "runtime/registry.h"

namespace sbw {

struct ComponentSpec {
  std::string name;
  std::string type;
  int64_t every = 1;
  std::map<std::string, std::string> remap;  // port name -> topic
  std::shared_ptr<ParamsBase> params;
  ConfigLocation where;
};

struct Deployment {
  std::string file;
  std::string name;
  std::string description;
  int64_t seed = 1;
  double period = 0.001;    // base period [s]
  double duration = 30.0;   // simulated time [s]
  std::string mode = "lockstep";
  std::string transport = "local";
  std::vector<ComponentSpec> components;

  // Derived at load.
  int64_t period_ns = 0;
  int64_t steps = 0;
  std::string resolved_yaml;  // every value, defaults included; loads back to the same deployment
  uint64_t hash = 0;          // FNV-1a 64 of resolved_yaml
  uint64_t run_id = 0;        // from hash and seed: the same run has the same id

  const ComponentSpec* find(const std::string& component) const;
};

// Overrides applied on top of the file (command line).
struct DeploymentOverrides {
  bool has_seed = false;
  int64_t seed = 0;
  bool has_duration = false;
  double duration = 0;
};

Deployment load_deployment(const std::string& path, const ComponentRegistry& registry,
                           const DeploymentOverrides& overrides = {});
Deployment parse_deployment(const std::string& yaml_text, const std::string& file_label,
                            const ComponentRegistry& registry, const DeploymentOverrides& overrides = {});

// Seed of one component: independent streams per component name.
uint64_t component_seed(const Deployment& d, const std::string& component);

}  // namespace sbw
