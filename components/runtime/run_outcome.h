#pragma once
// How a run (or one process of a distributed run) ended, with a structured
// cause: who stopped it, at which step, and what kind of failure it was. The
// launcher finds the root cause of a multi-process failure from the kinds
// (a process that reports a lost or failed peer is a consequence, not a
// cause), never by reading messages.

#include <cstdint>
#include <string>

namespace sbw {

enum class FailureKind {
  kNone,
  kDiverged,       // a component reported divergence (the plant beyond its limit)
  kNonFinite,      // an output field was not finite
  kStepFailed,     // a component's step reported a failure
  kException,      // a component threw
  kMissingInput,   // an input had no sample for the step it needs
  kPublishFailed,  // the transport could not send an output
  kFinishFailed,   // finishing a component failed (a recording could not be written)
  kOverrun,        // real time: a deadline overrun under the abort policy
  kInterrupted,    // a stop was requested (SIGINT/SIGTERM)
  kStartup,        // before step 0: peers missing, no start time
  kProcessDied,    // launcher: a process ended without writing its result
  // Consequences of another process's failure:
  kPeerFailed,    // a peer reported that it stopped
  kPeerLost,      // a peer's participant disappeared
  kPeerStalled,   // a peer made no progress for the input timeout
  kInputTimeout,  // an input's sample did not arrive within the input timeout
};

const char* failure_kind_name(FailureKind kind);
FailureKind failure_kind_of(const std::string& name);  // kNone if unknown
// True for the kinds that only report another process's failure.
bool is_consequence(FailureKind kind);

struct RunOutcome {
  enum class Code { kCompleted, kDiverged, kFailed } code = Code::kCompleted;
  int64_t steps_completed = 0;  // steps 0 .. steps_completed-1 ran fully
  std::string component;        // who stopped the run ("" if completed)
  int64_t step = -1;            // the step it stopped at (-1: completed, or before step 0)
  FailureKind kind = FailureKind::kNone;
  std::string peer;     // consequences: the peer blamed
  std::string message;  // for people
  // When the failure was detected (CLOCK_REALTIME, ns; 0: unknown): orders the
  // reports of different processes, whose step counters say nothing about
  // which of them noticed first (a stalled process notices last).
  int64_t detected_unix_ns = 0;

  bool completed() const { return code == Code::kCompleted; }
  static RunOutcome failure(FailureKind kind, int64_t step, std::string component, std::string message,
                            std::string peer = {});
};

// "completed", "diverged" or "failed" (summary.json), and back.
const char* outcome_code_name(RunOutcome::Code code);
RunOutcome::Code outcome_code_of(const std::string& name);

}  // namespace sbw
