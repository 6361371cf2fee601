#include "app/result_merge.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>

namespace sbw {
namespace {

// How strongly a stopped process is the cause: a process that died without a
// word first, then one that failed by itself, then one that only reports a peer.
int cause_rank(const RunOutcome& o, bool died) {
  if (died) return 0;
  return is_consequence(o.kind) ? 2 : 1;
}

// The result file of a process, or nothing if it is missing or unreadable.
bool read_result(const std::string& path, Json& out) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return false;
  std::ifstream in(path);
  out = Json::parse(in, nullptr, /*allow_exceptions=*/false);
  return !out.is_discarded() && out.is_object();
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
    outcomes[i] = read_outcome(p);
    if (!died) steps = std::min<int64_t>(steps, outcomes[i].steps_completed);
    if (!outcomes[i].completed()) {
      all_completed = false;
      const int rank = cause_rank(outcomes[i], died);
      // Among equals, the one that stopped first (a failure before step 0 counts as step 0).
      if (rank < root_rank || (rank == root_rank && std::max<int64_t>(0, outcomes[i].step) <
                                                       std::max<int64_t>(0, root->step))) {
        root = &outcomes[i];
        root_rank = rank;
      }
    }
    merged.processes.push_back(p);
  }
  if (run.results.recording) steps = std::min<int64_t>(steps, run.results.recording->rows);
  if (all_completed) {
    run.outcome = RunOutcome{};
  } else {
    run.outcome = *root;
  }
  run.outcome.steps_completed = steps;
  for (const ComponentSpec& c : d.components) run.order.push_back(c.name);
  run.simulated_seconds = static_cast<double>(steps * d.period_ns) * 1e-9;
  return merged;
}

}  // namespace sbw
