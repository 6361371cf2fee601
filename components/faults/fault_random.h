#pragma once
// Counter-based random numbers for faults: a function of (the fault's seed,
// the sample's step, a stream), so every consumer of a topic - in any process
// - draws the same number for the same sample, without shared state.

#include <cmath>
#include <cstdint>

#include "runtime/hashing.h"

namespace sbw::faults {

// Uniform in (0, 1).
inline double uniform(uint64_t seed, int64_t step, uint64_t stream = 0) {
  const uint64_t x = mix64(seed ^ mix64(static_cast<uint64_t>(step) * 0x9e3779b97f4a7c15ULL + stream));
  return (static_cast<double>(x >> 11) + 0.5) * 0x1.0p-53;
}

// Standard normal (Box-Muller on two streams).
inline double gaussian(uint64_t seed, int64_t step) {
  const double r = std::sqrt(-2.0 * std::log(uniform(seed, step, 1)));
  return r * std::cos(6.283185307179586 * uniform(seed, step, 2));
}

// A value moved towards its faulty version by the schedule's level: exactly
// the faulty value at level 1 (a ramp passes through the ones between).
inline double blend(double healthy, double faulty, double level) {
  return level >= 1.0 ? faulty : healthy + level * (faulty - healthy);
}

}  // namespace sbw::faults
