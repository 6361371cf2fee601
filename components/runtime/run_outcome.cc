#include "runtime/run_outcome.h"

#include <array>
#include <chrono>
#include <utility>

namespace sbw {
namespace {
constexpr std::array<std::pair<FailureKind, const char*>, 16> kNames = {{
    {FailureKind::kNone, "none"},
    {FailureKind::kDiverged, "diverged"},
    {FailureKind::kNonFinite, "non_finite_output"},
    {FailureKind::kStepFailed, "step_failed"},
    {FailureKind::kException, "exception"},
    {FailureKind::kMissingInput, "missing_input"},
    {FailureKind::kPublishFailed, "publish_failed"},
    {FailureKind::kFinishFailed, "finish_failed"},
    {FailureKind::kOverrun, "overrun"},
    {FailureKind::kInterrupted, "interrupted"},
    {FailureKind::kStartup, "startup"},
    {FailureKind::kProcessDied, "process_died"},
    {FailureKind::kPeerFailed, "peer_failed"},
    {FailureKind::kPeerLost, "peer_lost"},
    {FailureKind::kPeerStalled, "peer_stalled"},
    {FailureKind::kInputTimeout, "input_timeout"},
}};
}  // namespace

const char* failure_kind_name(FailureKind kind) {
  for (const auto& [k, name] : kNames)
    if (k == kind) return name;
  return "none";
}

FailureKind failure_kind_of(const std::string& name) {
  for (const auto& [k, n] : kNames)
    if (name == n) return k;
  return FailureKind::kNone;
}

bool is_consequence(FailureKind kind) {
  return kind == FailureKind::kPeerFailed || kind == FailureKind::kPeerLost || kind == FailureKind::kPeerStalled ||
         kind == FailureKind::kInputTimeout;
}

RunOutcome RunOutcome::failure(FailureKind kind, int64_t step, std::string component, std::string message,
                               std::string peer) {
  RunOutcome o;
  o.code = kind == FailureKind::kDiverged || kind == FailureKind::kNonFinite ? Code::kDiverged : Code::kFailed;
  o.steps_completed = step < 0 ? 0 : step;
  o.component = std::move(component);
  o.step = step;
  o.kind = kind;
  o.peer = std::move(peer);
  o.message = std::move(message);
  o.detected_unix_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  return o;
}

const char* outcome_code_name(RunOutcome::Code code) {
  switch (code) {
    case RunOutcome::Code::kCompleted:
      return "completed";
    case RunOutcome::Code::kDiverged:
      return "diverged";
    case RunOutcome::Code::kFailed:
      break;
  }
  return "failed";
}

RunOutcome::Code outcome_code_of(const std::string& name) {
  if (name == "completed") return RunOutcome::Code::kCompleted;
  if (name == "diverged") return RunOutcome::Code::kDiverged;
  return RunOutcome::Code::kFailed;
}

}  // namespace sbw
