#pragma once
// A campaign file (YAML, deployment/campaigns/): many runs of one base
// deployment, varied by overrides. docs/campaigns.md describes every key.
//
//   name: fault-tolerance
//   base: ../paper.yaml                      # the deployment, relative to this file
//   set: {components.plant.params.substeps: 5}   # overrides of every run
//   variants:                                # name -> overrides (default: one variant, "base")
//     ftc: {}
//     no_ftc: {components.controller.params.fault_compensation: false}
//   axes:                                    # name -> path and values
//     eta: {path: faults.paper.params.eta, linear: {from: 0.1, to: 1.0, count: 10}}
//     u_k: {path: faults.paper.params.u_k, values: [0, 10, 20]}
//     noise: {path: components.sensor.params.noise_std, range: {from: 1e-5, to: 1e-3, scale: log}}
//   sampling: grid                           # grid | {random: {count, seed}} | {latin_hypercube: {count, seed}}
//   repeat: 1                                # runs per point, seeds derived from the base seed
//   golden: true                             # one fault-free run per variant (deviation from it)
//   keep: metrics                            # metrics | failures | all: which runs keep their recording
//   run_time_limit: 120                      # [s] of wall time per run
//   jobs: 0                                  # workers (0: the number of cores)
//   transport: local                         # local: in the workers; dds: a `sbw launch` per run
//   dds: {max_parallel: 2, first_domain: 60}
//   report: {x: eta, y: u_k}                 # the axes of the report's heat maps
// Errors name the file, the line and the key path, like a deployment's.

#include <cstdint>
#include <string>
#include <vector>

#include "deployment/overrides.h"
#include "runtime/config.h"
#include "runtime/registry.h"

namespace sbw::campaign {

struct Variant {
  std::string name;
  Overrides overrides;
};

struct Axis {
  std::string name;
  std::string path;
  std::vector<double> values;  // grid: the values; sampling from a list: its entries
  bool is_range = false;       // sampling: a continuous range
  double from = 0, to = 0;
  bool log_scale = false;
  ConfigLocation where;
};

struct CampaignSpec {
  std::string file;   // as given
  std::string text;   // the file's content
  uint64_t hash = 0;  // FNV-1a 64 of the text: shards of one campaign share it
  std::string name;
  std::string description;
  std::string base;  // the base deployment's path, resolved against the file's directory
  Overrides set;
  std::vector<Variant> variants;
  std::vector<Axis> axes;
  enum class Sampling { kGrid, kRandom, kLatinHypercube } sampling = Sampling::kGrid;
  int64_t samples = 0;  // random, latin hypercube: how many points
  uint64_t sampling_seed = 1;
  int64_t repeat = 1;
  bool golden = true;
  enum class Keep { kMetrics, kFailures, kAll } keep = Keep::kMetrics;
  double run_time_limit = 120;
  int64_t jobs = 0;
  std::string transport = "local";
  int64_t dds_max_parallel = 2;
  int64_t dds_first_domain = 60;
  std::string report_x, report_y;
};

// Reads and checks a campaign file: every key, every value, and every axis
// and variant path against the base deployment (each is tried on it, so a
// path the deployment does not have is an error here, located at the axis).
CampaignSpec load_campaign(const std::string& path, const ComponentRegistry& registry);

}  // namespace sbw::campaign

template <>
struct sbw::EnumNames<sbw::campaign::CampaignSpec::Keep> {
  using K = sbw::campaign::CampaignSpec::Keep;
  static constexpr std::pair<K, const char*> values[] = {
      {K::kMetrics, "metrics"}, {K::kFailures, "failures"}, {K::kAll, "all"}};
};
