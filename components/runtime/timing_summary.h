#pragma once
// Percentiles of real-time measurements, for summary.json and the printed summary.

#include <cstdint>
#include <vector>

#include "runtime/executor.h"

namespace sbw {

struct Percentiles {
  double p50 = 0, p99 = 0, max = 0;
  int64_t count = 0;
};

// Nearest-rank percentiles (the vector is sorted in place).
Percentiles percentiles(std::vector<float>& values);

struct TimingSummary {
  int64_t steps = 0, deadline_misses = 0, overruns = 0, stale_steps = 0;
  Percentiles compute_us, input_age_us;
};

TimingSummary summarize(ComponentTiming& timing);

}  // namespace sbw
