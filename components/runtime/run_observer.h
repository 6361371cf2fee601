#pragma once
// Observers of a run (libcosim's `observer`): the executor calls them after
// each step of its process and at the end. Progress output, a live status
// line or a campaign's wall-time guard hang off a run this way, never inside
// a component and never found by type.

#include <cstdint>

#include "runtime/run_outcome.h"

namespace sbw {

class RunObserver {
 public:
  virtual ~RunObserver() = default;
  virtual void run_started(int64_t steps) {}
  // Every component of this process has run step `step` (or was not due).
  virtual void step_complete(int64_t step) {}
  virtual void run_finished(const RunOutcome& outcome) {}
};

}  // namespace sbw
