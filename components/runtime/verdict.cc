#include "runtime/verdict.h"

namespace sbw {

Verdict verdict_of(const RunOutcome& outcome, const RunResults& results) {
  switch (outcome.code) {
    case RunOutcome::Code::kDiverged:
      return Verdict::kDiverged;
    case RunOutcome::Code::kFailed:
      return Verdict::kFailed;
    case RunOutcome::Code::kCompleted:
      break;
  }
  if (!results.metrics) return Verdict::kCompleted;
  return results.metrics->held() ? Verdict::kHeld : Verdict::kViolated;
}

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::kHeld:
      return "held";
    case Verdict::kViolated:
      return "violated";
    case Verdict::kDiverged:
      return "diverged";
    case Verdict::kFailed:
      return "failed";
    case Verdict::kCompleted:
      break;
  }
  return "completed";
}

}  // namespace sbw
