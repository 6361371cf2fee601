#include "launch/result_merge.h"
#include "runtime/step_time.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>

namespace sbw {
namespace {

// How strongly a stopped process is the cause: a process that died without a
// word first, then one that failed by itself, then one that only reports a peer.
// Among reports of a peer, those that name a peer that sent nothing
// (input_timeout, peer_lost) before those that only saw a peer stop or fall
// behind (peer_failed, peer_stalled): a peer waiting for a stalled one falls
// behind too, and may be reported first (the reference's stall check can
// fire before the observer's input timeout on the stalled sensor).
int cause_rank(const RunOutcome& o, bool died) {
  if (died) return 0;
  if (!is_consequence(o.kind)) return 1;
  return o.kind == FailureKind::kInputTimeout || o.kind == FailureKind::kPeerLost ? 2 : 3;
}

// The result file of a process, or nothing if it is missing or unreadable.
bool read_result(const std::string& path, Json& out) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return false;
  std::ifstream in(path);
  out = Json::parse(in, nullptr, /*allow_exceptions=*/false);
  return !out.is_discarded() && out.is_object();
}

// Index of the process that hosts `component`, or -1.
int process_of(const Deployment& d, const std::vector<ChildExit>& exits, const std::string& component) {
  for (std::size_t i = 0; i < exits.size(); ++i)
    for (const ComponentSpec* c : d.members(exits[i].name))
      if (c->name == component) return static_cast<int>(i);
  return -1;
}

// Whether `a` was noticed before `b`: by the clock when both carry a time
// (processes' step counters do not order their reports), else by step.
bool noticed_before(const RunOutcome& a, const RunOutcome& b) {
  if (a.detected_unix_ns > 0 && b.detected_unix_ns > 0) return a.detected_unix_ns < b.detected_unix_ns;
  return std::max<int64_t>(0, a.step) < std::max<int64_t>(0, b.step);
}

// When every failure only reports a peer, the cause is the peer that went
// quiet first (below).
RunOutcome blamed_peer(const RunOutcome& first, const Deployment& d, const std::vector<ChildExit>& exits,
                       const std::vector<RunOutcome>& outcomes) {
  // Walk who-blames-whom from the first report; the culprit is the peer that
  // noticed its own failure the longest after the report blaming it (a
  // stalled process finds out when it runs again, seconds later; processes
  // that only waited for each other notice within milliseconds of each
  // other, in an order the machine's load can shuffle).
  const RunOutcome* at = &first;
  const RunOutcome* best_at = nullptr;
  const RunOutcome* best_peer = nullptr;
  int64_t best_gap = 0;
  std::vector<int> visited;
  for (std::size_t hops = 0; hops < outcomes.size() && is_consequence(at->kind) && !at->peer.empty(); ++hops) {
    const int i = process_of(d, exits, at->peer);
    if (i < 0 || outcomes[i].completed()) break;                               // not ours, or it ran to the end
    if (std::find(visited.begin(), visited.end(), i) != visited.end()) break;  // round the loop
    visited.push_back(i);
    const RunOutcome& peer = outcomes[i];
    const bool timed = at->detected_unix_ns > 0 && peer.detected_unix_ns > 0;
    const int64_t gap = timed ? peer.detected_unix_ns - at->detected_unix_ns : (noticed_before(*at, peer) ? 1 : 0);
    if (gap > best_gap) {
      best_gap = gap;
      best_at = at;
      best_peer = &peer;
    }
    at = &peer;
  }
  if (best_peer == nullptr) return first;
  RunOutcome named = *best_at;
  named.component = best_at->peer;
  named.peer.clear();
  named.message =
      "'" + best_at->peer + "' sent nothing for step " + std::to_string(best_at->step) +
      " (it stalled or was unreachable, and reported a failure only after its peers: " + best_peer->message +
      "); first seen by '" + best_at->component + "': " + best_at->message;
  return named;
}

}  // namespace

MergedRun merge_process_results(const Deployment& d, const std::vector<ChildExit>& exits,
                                const std::vector<std::string>& result_files) {
  MergedRun merged;
  RunReport& run = merged.report;
  int64_t steps = d.steps;
  bool all_completed = true;
  const RunOutcome* root = nullptr;
  int root_rank = std::numeric_limits<int>::max();
  std::vector<RunOutcome> outcomes(exits.size());
  for (std::size_t i = 0; i < exits.size(); ++i) {
    const ChildExit& ch = exits[i];
    Json p;
    const bool died = !read_result(result_files[i], p);
    if (died) {
      std::vector<std::string> names;
      for (const ComponentSpec* c : d.members(ch.name)) names.push_back(c->name);
      p = Json::object();
      p["process"] = ch.name;
      p["components"] = names;
      write_outcome(p, RunOutcome::failure(FailureKind::kProcessDied, -1, ch.name,
                                           "process " + ch.describe() + " before writing its result"));
      p["steps_completed"] = 0;
    }
    p["exit"] = ch.describe();
    if (p.contains("results")) {
      const RunResults r = results_from(p["results"]);
      if (r.metrics) run.results.metrics = r.metrics;
      if (r.recording) run.results.recording = r.recording;
      for (const auto& [name, f] : r.faults) {  // every process knows the schedule; events add up
        FaultReport& merged_fault = run.results.faults[name];
        const int64_t events = merged_fault.delivery_events + f.delivery_events;
        merged_fault = f;
        merged_fault.delivery_events = events;
      }
    }
    if (p.contains("timing"))
      for (const auto& [name, t] : p["timing"].items()) {
        run.timing[name] = timing_from(t);
        run.realtime = true;
      }
    merged.launch_to_step0_seconds = std::max(merged.launch_to_step0_seconds, p.value("seconds_to_step0", -1.0));
    run.foreign_samples_discarded += p.value("foreign_samples_discarded", int64_t{0});
    outcomes[i] = read_outcome(p);
    if (!died) steps = std::min<int64_t>(steps, outcomes[i].steps_completed);
    if (!outcomes[i].completed()) {
      all_completed = false;
      const int rank = cause_rank(outcomes[i], died);
      // Among failures by themselves, the one at the first step (a failure
      // before step 0 counts as step 0); among reports of a peer, the one
      // noticed first.
      const bool earlier = root == nullptr ? true
                           : rank >= 2     ? noticed_before(outcomes[i], *root)
                                           : std::max<int64_t>(0, outcomes[i].step) < std::max<int64_t>(0, root->step);
      if (rank < root_rank || (rank == root_rank && earlier)) {
        root = &outcomes[i];
        root_rank = rank;
      }
    }
    merged.processes.push_back(p);
  }
  // The steps are the processes' (those that lived to report them). Not the
  // recording's rows: a live real-time recorder writes no row before each of
  // its inputs has delivered once, so a run whose every process did all its
  // steps would read "completed after 29993 of 30000 steps". The rows are
  // reported on their own (rows_recorded).
  if (all_completed) {
    run.outcome = RunOutcome{};
  } else {
    run.outcome = root_rank >= 2 ? blamed_peer(*root, d, exits, outcomes) : *root;
  }
  run.outcome.steps_completed = steps;
  for (const ComponentSpec& c : d.components) run.order.push_back(c.name);
  run.simulated_seconds = seconds_of_ns(steps * d.period_ns);
  return merged;
}

}  // namespace sbw
