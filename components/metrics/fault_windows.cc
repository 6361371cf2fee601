#include "metrics/fault_windows.h"
#include "runtime/step_time.h"

#include <algorithm>
#include <cmath>

namespace sbw {

void FaultWindows::close_window(Tracker& tr, double t_end) {
  FaultWindowMetrics& w = tr.current;
  w.end = t_end;
  w.rms_error = tr.steps > 0 ? std::sqrt(tr.sum_sq / static_cast<double>(tr.steps)) : 0.0;
  tr.done.push_back(w);
  tr.open = false;
}

double FaultWindows::recovery(const Tracker& tr, int64_t until, double period) {
  if (tr.last_outside < 0) return 0.0;
  if (tr.last_outside >= until) return -1.0;  // still outside at the next onset, or at the end
  return static_cast<double>(tr.last_outside - tr.onset + 1) * period;
}

void FaultWindows::add(int64_t k, double t, double period, double e, double ratio) {
  if (faults_ == nullptr) return;
  t = round_to_ns(t);
  last_step_ = k;
  last_t_ = t;
  period_ = period;
  const double abs_e = std::fabs(e);
  for (std::size_t i = 0; i < trackers_.size(); ++i) {
    const FaultInstance& f = faults_->faults()[i];
    Tracker& tr = trackers_[i];
    const bool active = f.schedule.active(k);
    if (active && !tr.open) {  // an onset: the previous window's recovery ends here
      if (!tr.done.empty()) tr.done.back().recovery_time = recovery(tr, k - 1, period);
      tr.open = true;
      tr.current = FaultWindowMetrics{};
      tr.current.fault = f.name();
      tr.current.index = static_cast<int64_t>(tr.done.size());
      tr.current.start = t;
      tr.sum_sq = 0;
      tr.steps = 0;
      tr.onset = k;
      tr.last_outside = -1;
    } else if (!active && tr.open) {
      close_window(tr, t);
    }
    if (tr.open) {
      FaultWindowMetrics& w = tr.current;
      tr.sum_sq += e * e;
      ++tr.steps;
      w.max_abs_error = std::max(w.max_abs_error, abs_e);
      w.iae += abs_e * period;
      if (std::isfinite(ratio)) w.max_funnel_ratio = std::max(w.max_funnel_ratio, ratio);
      if (!(ratio < 1.0)) ++w.violations;
    }
    if (tr.onset >= 0 && abs_e > band_) tr.last_outside = k;
  }
}

std::vector<FaultWindowMetrics> FaultWindows::result() const {
  std::vector<FaultWindowMetrics> out;
  for (const Tracker& tr0 : trackers_) {
    Tracker tr = tr0;
    if (tr.open) close_window(tr, last_t_ + period_);
    if (!tr.done.empty()) tr.done.back().recovery_time = recovery(tr, last_step_, period_);
    out.insert(out.end(), tr.done.begin(), tr.done.end());
  }
  return out;
}

}  // namespace sbw
