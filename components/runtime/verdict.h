#pragma once
// The verdict of a run: did the controller keep the tracking error inside the
// prescribed funnel? From the outcome and the run's metrics.
//   held      completed, inside the funnel at every step
//   violated  completed, outside the funnel at least once
//   diverged  stopped early: a state or output left its bounds
//   failed    stopped early for any other reason (peer lost, write error, ...)
//   completed completed, but there is nothing to judge (no run_metrics component)

#include "runtime/run_outcome.h"
#include "runtime/run_results.h"

namespace sbw {

enum class Verdict { kHeld, kViolated, kDiverged, kFailed, kCompleted };

Verdict verdict_of(const RunOutcome& outcome, const RunResults& results);
const char* verdict_name(Verdict v);

}  // namespace sbw
