#include "control_math/ppc.h"

#include <cmath>
#include <stdexcept>

namespace sbw::control {

namespace {
// How far inside the open interval a clamped ratio is placed (relative to its width).
constexpr double kEdgeFraction = 1e-9;
}  // namespace

PpcTransform::PpcTransform(double rho_min, double rho_max)
    : rho_min_(rho_min), rho_max_(rho_max), z_offset_(0.5 * std::log(rho_min / rho_max)) {
  if (!(rho_min > 0) || !(rho_max > 0)) throw std::invalid_argument("PpcTransform: rho_min and rho_max must be > 0");
}

double PpcTransform::phi(double xi) const {
  // Written with tanh-like ratio of exponentials, stable for large |xi|.
  if (xi >= 0) {
    double e = std::exp(-2.0 * xi);
    return (rho_max_ - rho_min_ * e) / (1.0 + e);
  }
  double e = std::exp(2.0 * xi);
  return (rho_max_ * e - rho_min_) / (e + 1.0);
}

double PpcTransform::xi_of_ratio(double r) const { return 0.5 * std::log((r + rho_min_) / (rho_max_ - r)); }

bool PpcTransform::limit_ratio(double& r) const {
  if (r > -rho_min_ && r < rho_max_) return true;
  const double margin = kEdgeFraction * (rho_min_ + rho_max_);
  if (r >= rho_max_)
    r = rho_max_ - margin;
  else if (r <= -rho_min_)
    r = -rho_min_ + margin;
  // NaN stays NaN: divergence must surface.
  return false;
}

PpcResult PpcTransform::evaluate(double chi_1, double mu) const {
  PpcResult out;
  double r = chi_1 / mu;
  out.inside = limit_ratio(r);
  out.ratio = r;
  transform(r, mu, out.xi, out.z1, out.psi);
  return out;
}

}  // namespace sbw::control
