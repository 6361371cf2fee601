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

// Standard normal by the inverse of its distribution function (Acklam's
// rational approximation, relative error below 1.2e-9): one uniform, and a
// logarithm only in the tails (p < 0.02425 or p > 0.97575).
inline double gaussian(uint64_t seed, int64_t step) {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                                 1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                 6.680131188771972e+01, -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                 -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                 3.754408661907416e+00};
  const double p = uniform(seed, step, 1);
  constexpr double low = 0.02425, high = 1 - 0.02425;
  if (p < low || p > high) {
    const double q = std::sqrt(-2 * std::log(p < low ? p : 1 - p));
    const double x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
                     ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    return p < low ? x : -x;
  }
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

// A value moved towards its faulty version by the schedule's level: exactly
// the faulty value at level 1 (a ramp passes through the ones between).
inline double blend(double healthy, double faulty, double level) {
  return level >= 1.0 ? faulty : healthy + level * (faulty - healthy);
}

}  // namespace sbw::faults
