#pragma once
// Command-line overrides of a deployment: `--set dotted.path=value`.
//
// An override replaces (or adds) one node of the deployment's YAML tree
// before the tree is parsed, so a bad value gets the same checks and the same
// located error as a bad file - located at the override instead of a line:
//   --set components.plant.params.substeps=-2: components.plant.params.substeps: must be in [1, 10000], got -2
// The path is a dotted key path; `name[i]` (or a numeric key `name.i`)
// indexes a list. Missing mappings on the way are created, so a parameter
// that the file leaves at its default can be set. The value is YAML text:
// `4`, `0.001`, `[0.1, 0, 0, 0]`, `{noise_std: 0.001}`, `abc`.
// This is the one way to vary a run: the command line, the tests, the
// benchmarks and the scripts all use it (never text replacement).

#include <yaml-cpp/yaml.h>

#include <memory>
#include <string>
#include <vector>

#include "runtime/config.h"

namespace sbw {

struct Override {
  Override() = default;
  Override(std::string p, std::string v, std::string l = {})
      : path(std::move(p)), value(std::move(v)), label(std::move(l)) {}

  std::string path;   // components.plant.params.substeps, hosts.a.address, initial_state[0]
  std::string value;  // YAML text
  std::string label;  // how errors name it, if not "--set path=value" (a campaign file's line)

  // "path=value" as given to --set; throws ConfigError naming it if malformed.
  static Override parse(const std::string& assignment);
  // How errors name it: "--set path=value".
  std::string origin() const;
};

using Overrides = std::vector<Override>;

// Shorthands for the common overrides (the command line's --seed, --duration, --domain-id).
Override set_seed(int64_t seed);
Override set_duration(double seconds);
Override set_domain_id(int64_t domain_id);

// Applies `overrides` in order to `root` (a mapping) and returns the nodes
// they wrote, for error locations. Throws ConfigError naming the override for
// a path that cannot be followed (through a scalar, an index out of range) or
// a value that is not YAML.
std::shared_ptr<const OverrideOrigins> apply_overrides(YAML::Node& root, const Overrides& overrides);

}  // namespace sbw
