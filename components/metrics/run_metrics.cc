#include "metrics/run_metrics.h"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "runtime/atomic_file.h"

namespace sbw {

RunMetricsComponent::RunMetricsComponent(std::string name, const Params& params, const BuildContext& ctx)
    : Component(std::move(name)), params_(params), metrics_(params.settle_time), faults_(ctx.faults) {
  auto file = [&ctx](const char* role) {
    auto it = ctx.files.find(role);
    return it == ctx.files.end() ? std::string() : it->second;
  };
  save_trajectory_ = file("save_trajectory");
  const std::string golden = file("golden");
  if (!golden.empty()) {
    std::ifstream in(golden, std::ios::binary);
    if (!in)
      throw std::runtime_error(fmt::format("cannot read the golden trajectory '{}': {}", golden, std::strerror(errno)));
    double v;
    while (in.read(reinterpret_cast<char*>(&v), sizeof v)) golden_.push_back(v);
  }
  reset();
}

void RunMetricsComponent::reset() {
  metrics_ = MetricsAccumulator(params_.settle_time);
  windows_ = FaultWindows(faults_.get(), params_.recovery_band);
  trajectory_.clear();
}

StepStatus RunMetricsComponent::finish() {
  if (save_trajectory_.empty()) return StepStatus::ok();
  try {
    write_file_atomically(save_trajectory_, std::string(reinterpret_cast<const char*>(trajectory_.data()),
                                                        trajectory_.size() * sizeof(double)));
  } catch (const FileWriteError& e) {
    return StepStatus::failed(e.what());
  }
  return StepStatus::ok();
}

void RunMetricsComponent::write_results(RunResults& results) const {
  RunMetrics m = metrics_.result();
  m.recovery_band = params_.recovery_band;
  m.windows = windows_.result();
  results.metrics = m;
}

StepStatus RunMetricsComponent::step(const StepContext& ctx) {
  const msg::Reference& ref = reference_.get();
  const double chi_1 = measurement_.get().y() - ref.y_d();
  const double e = plant_state_.get().delta_f() - ref.y_d();
  const double bound = (chi_1 >= 0 ? params_.rho_max : params_.rho_min) * ref.mu();
  // No valid bound (real time: no reference received yet) counts as outside.
  const double ratio = bound > 0 ? std::fabs(chi_1) / bound : std::numeric_limits<double>::infinity();
  metrics_.add(ctx.time, ctx.period, ratio, e, command_.get().u_m());
  windows_.add(ctx.step, ctx.time, ctx.period, e, ratio);
  const msg::StateEstimate& est = estimate_.get();
  if (est.n_states() > 0) metrics_.add_observer_error(est.x_hat()[0] - plant_state_.get().delta_f());
  const double delta_f = plant_state_.get().delta_f();
  if (!golden_.empty() && static_cast<std::size_t>(ctx.step) < golden_.size())
    metrics_.add_golden_deviation(std::fabs(delta_f - golden_[static_cast<std::size_t>(ctx.step)]));
  if (!save_trajectory_.empty()) trajectory_.push_back(delta_f);
  // Real-time mode stamps publication times: end-to-end latency of this step's
  // sensor sample to its applied torque (both from step k, same host clock).
  const msg::SampleHeader& sensed = measurement_.get().header();
  const msg::SampleHeader& applied = actuation_.get().header();
  if (sensed.publish_time_ns() > 0 && applied.publish_time_ns() > 0 && sensed.step() == ctx.step &&
      applied.step() == ctx.step)
    metrics_.add_latency(static_cast<float>(applied.publish_time_ns() - sensed.publish_time_ns()) * 1e-3f);
  out_.sample().chi_1(chi_1);
  return StepStatus::ok();
}

}  // namespace sbw
