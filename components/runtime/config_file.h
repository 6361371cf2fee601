#pragma once
// Reading a configuration file (deployment, campaign) with bounds, so hostile
// input gets a clear error quickly: a regular file of at most 1 MiB, YAML
// whose mappings have no duplicate keys and whose nesting is at most
// kMaxConfigDepth deep. Every error names the file (and the line and key
// path where there is one).

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <string>

#include "runtime/config.h"

namespace sbw {

inline constexpr std::size_t kMaxConfigFileBytes = 1 << 20;
inline constexpr int kMaxConfigDepth = 64;

// `what`: "deployment file", "campaign file". Throws ConfigError.
std::string read_config_file(const std::string& path, const std::string& what);

// YAML::Load with located errors, then the duplicate-key and depth checks.
YAML::Node load_config_yaml(const std::string& text, const ConfigLocation& root);

}  // namespace sbw
