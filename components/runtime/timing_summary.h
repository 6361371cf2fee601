#pragma once
// Percentiles of real-time measurements, for summary.json and the printed summary.

#include <cstdint>
#include <string>
#include <vector>

#include "runtime/realtime.h"
#include "runtime/run_results.h"

namespace sbw {

// Nearest-rank percentiles (the vector is sorted in place).
Percentiles percentiles(std::vector<float>& values);

// One component's real-time figures: the one struct, serialised once (run/result_json.h).
struct TimingSummary {
  int64_t steps = 0, deadline_misses = 0, overruns = 0, stale_steps = 0;
  int64_t skipped_steps = 0, injected_steps = 0;  // timing faults
  int64_t stale_skipped_steps = 0;                // skipped: a WhenStale::kSkipStep input was late
  int64_t delayed_inputs_waited = 0;              // a delayed input came after the release, within the wait
  int64_t pauses = 0, paused_ns = 0;              // realtime.pause_after_us: the run's pauses it made
  Percentiles compute_us, input_age_us;
  std::string first_stale_input;
};

TimingSummary summarize(ComponentTiming& timing);

}  // namespace sbw
