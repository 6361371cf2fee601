#pragma once
// Exit codes of the sbw command (README.md, docs/deployment-format.md).

#include "runtime/verdict.h"

namespace sbw {

inline constexpr int kExitHeld = 0;      // completed; inside the funnel (or nothing to judge)
inline constexpr int kExitError = 1;     // anything unexpected
inline constexpr int kExitConfig = 2;    // configuration error: nothing was run
inline constexpr int kExitDiverged = 3;  // results written
inline constexpr int kExitFailed = 4;    // results written up to the failure
inline constexpr int kExitViolated = 5;  // completed, but the tracking error left the funnel

inline int exit_code_of(Verdict v) {
  switch (v) {
    case Verdict::kHeld:
    case Verdict::kCompleted:
      return kExitHeld;
    case Verdict::kViolated:
      return kExitViolated;
    case Verdict::kDiverged:
      return kExitDiverged;
    case Verdict::kFailed:
      break;
  }
  return kExitFailed;
}

}  // namespace sbw
