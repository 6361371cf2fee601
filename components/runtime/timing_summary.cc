#include "runtime/timing_summary.h"

#include <algorithm>
#include <cmath>

namespace sbw {

Percentiles percentiles(std::vector<float>& v) {
  Percentiles p;
  p.count = static_cast<int64_t>(v.size());
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto rank = [&](double q) {
    const std::size_t i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
    return static_cast<double>(v[std::min(i, v.size() - 1)]);
  };
  p.p50 = rank(0.50);
  p.p99 = rank(0.99);
  p.max = v.back();
  return p;
}

TimingSummary summarize(ComponentTiming& t) {
  TimingSummary s;
  s.steps = t.steps;
  s.deadline_misses = t.deadline_misses;
  s.overruns = t.overruns;
  s.stale_steps = t.stale_steps;
  s.skipped_steps = t.skipped_steps;
  s.stale_skipped_steps = t.stale_skipped_steps;
  s.injected_steps = t.injected_steps;
  s.delayed_inputs_waited = t.delayed_inputs_waited;
  s.pauses = t.pauses;
  s.paused_ns = t.paused_ns;
  s.compute_us = percentiles(t.compute_us);
  s.input_age_us = percentiles(t.input_age_us);
  s.first_stale_input = t.first_stale;
  return s;
}

}  // namespace sbw
