#pragma once
// cos(d) for the RK4 stage angles of one control step, from one sin/cos pair.
//
// The plant evaluates cos(delta_f) four times per RK4 substep (eq. 2-4), 20
// to 40 times per control step, at angles within a few milliradians of the
// angle at the start of the step: a large share of a run's time
// (docs/benchmarks/performance.md). Here
//   cos(d0 + e) = cos(d0) cos(e) - sin(d0) sin(e)
// with cos(e), sin(e) by their Taylor series to e^6 and e^7: for |e| <= 1/64
// the first omitted terms (e^8/8!, e^9/9!) are below 1e-19, so the result is
// within a few ulp of std::cos (test CosineNear.*). Farther angles (a
// diverging run) fall back to std::cos. Pure arithmetic: the same bits on
// every machine that computes std::sin/std::cos the same.

#include <cmath>

namespace sbw::plant {

class CosineNear {
 public:
  static constexpr double kMaxOffset = 1.0 / 64.0;  // [rad]

  explicit CosineNear(double d0) : d0_(d0), c0_(std::cos(d0)), s0_(std::sin(d0)) {}

  double operator()(double d) const {
    const double e = d - d0_;
    if (!(std::fabs(e) <= kMaxOffset)) return std::cos(d);
    const double e2 = e * e;
    const double cos_e = 1.0 - e2 * (1.0 / 2 - e2 * (1.0 / 24 - e2 * (1.0 / 720)));
    const double sin_e = e * (1.0 - e2 * (1.0 / 6 - e2 * (1.0 / 120 - e2 * (1.0 / 5040))));
    return c0_ * cos_e - s0_ * sin_e;
  }

 private:
  double d0_, c0_, s0_;
};

}  // namespace sbw::plant
