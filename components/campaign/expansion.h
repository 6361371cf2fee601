#pragma once
// The runs of a campaign, in a fixed order: for every variant its golden
// (fault-free) run first, then every point of the axes (grid, random or latin
// hypercube sample) times `repeat`. A run is a list of overrides of the base
// deployment; its identity is the scenario hash of the deployment they give.

#include <cstdint>
#include <string>
#include <vector>

#include "campaign/campaign_file.h"

namespace sbw::campaign {

struct RunSpec {
  int64_t index = 0;  // position in the campaign
  std::string variant;
  bool golden = false;
  std::vector<double> point;  // one value per axis (empty for a golden run)
  int64_t repeat = 0;
  int64_t seed = 0;
  Overrides overrides;  // set, variant, axes, seed (golden: no faults)
};

// The points of the axes: the grid (the first axis varies slowest), or
// `samples` random or latin-hypercube points from the sampling seed.
std::vector<std::vector<double>> axis_points(const CampaignSpec& c);

// The seed of repeat r of a run whose deployment has seed `base`: the base
// seed itself for r = 0, a derived one otherwise (the same for every variant
// and point, so they are compared on the same noise).
int64_t repeat_seed(int64_t base, int64_t r);

// Every run of the campaign. `base_seed` is the base deployment's seed.
std::vector<RunSpec> expand(const CampaignSpec& c, int64_t base_seed);

// The runs of shard `shard` of `shards` (every shards-th run, from `shard`).
std::vector<RunSpec> shard_of(const std::vector<RunSpec>& runs, int64_t shard, int64_t shards);

}  // namespace sbw::campaign
