#include "campaign/expansion.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "runtime/config.h"
#include "runtime/hashing.h"
#include "runtime/rng.h"

namespace sbw::campaign {
namespace {

// A value of axis `a` at a fraction u in [0, 1) of its range (or its list).
double at_fraction(const Axis& a, double u) {
  if (!a.is_range) {
    const auto i = std::min(a.values.size() - 1, static_cast<std::size_t>(u * static_cast<double>(a.values.size())));
    return a.values[i];
  }
  if (a.log_scale) return std::exp(std::log(a.from) + u * (std::log(a.to) - std::log(a.from)));
  return a.from + u * (a.to - a.from);
}

}  // namespace

std::vector<std::vector<double>> axis_points(const CampaignSpec& c) {
  std::vector<std::vector<double>> points;
  if (c.axes.empty()) return {{}};
  if (c.sampling == CampaignSpec::Sampling::kGrid) {
    points.push_back({});
    for (const Axis& a : c.axes) {
      std::vector<std::vector<double>> next;
      for (const auto& p : points)
        for (double v : a.values) {
          next.push_back(p);
          next.back().push_back(v);
        }
      points = std::move(next);
    }
    return points;
  }
  Rng rng(mix64(c.sampling_seed));
  const auto n = static_cast<std::size_t>(c.samples);
  points.assign(n, std::vector<double>(c.axes.size()));
  for (std::size_t j = 0; j < c.axes.size(); ++j) {
    if (c.sampling == CampaignSpec::Sampling::kRandom) {
      for (std::size_t i = 0; i < n; ++i) points[i][j] = at_fraction(c.axes[j], rng.uniform());
    } else {
      // Latin hypercube: one point in each of n equal strata of every axis,
      // the strata of each axis in a seeded random order (Fisher-Yates).
      std::vector<std::size_t> strata(n);
      std::iota(strata.begin(), strata.end(), 0);
      for (std::size_t i = n; i > 1; --i) std::swap(strata[i - 1], strata[rng.next_u64() % i]);
      for (std::size_t i = 0; i < n; ++i)
        points[i][j] =
            at_fraction(c.axes[j], (static_cast<double>(strata[i]) + rng.uniform()) / static_cast<double>(n));
    }
  }
  return points;
}

int64_t repeat_seed(int64_t base, int64_t r) {
  if (r == 0) return base;
  return static_cast<int64_t>(mix64(static_cast<uint64_t>(base) ^ fnv1a64("repeat:" + std::to_string(r))) >> 1);
}

std::vector<RunSpec> expand(const CampaignSpec& c, int64_t base_seed) {
  std::vector<RunSpec> runs;
  const std::vector<std::vector<double>> points = axis_points(c);
  for (const Variant& v : c.variants) {
    Overrides common = c.set;
    common.insert(common.end(), v.overrides.begin(), v.overrides.end());
    if (c.golden) {
      RunSpec g;
      g.variant = v.name;
      g.golden = true;
      g.seed = base_seed;
      g.overrides = common;
      g.overrides.push_back({"faults", "{}", ""});  // fault-free
      runs.push_back(g);
    }
    for (const auto& p : points)
      for (int64_t r = 0; r < c.repeat; ++r) {
        RunSpec s;
        s.variant = v.name;
        s.point = p;
        s.repeat = r;
        s.seed = repeat_seed(base_seed, r);
        s.overrides = common;
        for (std::size_t j = 0; j < c.axes.size(); ++j)
          s.overrides.push_back({c.axes[j].path, format_double(p[j]), ""});
        s.overrides.push_back(set_seed(s.seed));
        runs.push_back(s);
      }
  }
  for (std::size_t i = 0; i < runs.size(); ++i) runs[i].index = static_cast<int64_t>(i);
  return runs;
}

std::vector<RunSpec> shard_of(const std::vector<RunSpec>& runs, int64_t shard, int64_t shards) {
  std::vector<RunSpec> out;
  for (const RunSpec& r : runs)
    if (r.index % shards == shard) out.push_back(r);
  return out;
}

}  // namespace sbw::campaign
