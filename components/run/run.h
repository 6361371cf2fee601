#pragma once
// Running a deployment in one process: build the components, wire them over
// the local transport, run the executor, and write the results (resolved
// deployment, recording, summary.json) into a directory.

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "run/deployment_graph.h"
#include "run/result_json.h"
#include "run/run_files.h"
#include "deployment/deployment.h"
#include "runtime/executor.h"
#include "runtime/timing_summary.h"
#include "runtime/verdict.h"

namespace sbw {

struct RunOptions {
  std::string out_dir;  // "" = write no files (benchmarks)
  // progress(steps_done, steps_total), called about every 10 % of the run.
  std::function<void(int64_t, int64_t)> progress;
  const std::atomic<bool>* stop = nullptr;        // polled between steps (SIGINT/SIGTERM)
  const std::atomic<int>* stop_signal = nullptr;  // the signal that set *stop, named in the summary
  std::map<std::string, std::string> files;       // BuildContext::files (campaigns: golden trajectories)
  // Lockstep: at most this many times real time (run/pacing_observer.h); 0: as fast as it goes.
  double pace_rate = 0;
};

// An interrupted run's outcome names the signal that stopped it ("step 812:
// interrupted by SIGINT"); other outcomes stay.
void name_interruption(RunOutcome& outcome, const std::atomic<int>* stop_signal);

struct RunReport {
  RunOutcome outcome;
  RunResults results;  // metrics (if a run_metrics component ran), recording
  double wall_seconds = 0;
  double real_time_factor = 0;  // simulated seconds per wall second
  std::vector<std::string> order;
  double simulated_seconds = 0;
  bool realtime = false;
  std::map<std::string, TimingSummary> timing;  // real-time mode, by component
  int64_t foreign_samples_discarded = 0;        // over DDS: samples of another run (dds/middleware.h)

  Verdict verdict() const { return verdict_of(outcome, results); }
  // The run's metrics; throws std::logic_error if it had no run_metrics component.
  const RunMetrics& metrics() const;
};

// The release time of step 0 for a one-process real-time run: a little after now.
std::chrono::steady_clock::time_point realtime_start_soon();

// Builds and wires the components without running: the execution order.
std::vector<std::string> check_wiring(const Deployment& d, const ComponentRegistry& registry);

RunReport run_deployment(const Deployment& d, const ComponentRegistry& registry, const RunOptions& options);

// summary.json content (plus `extra` keys at the end), and the same summary in a few readable lines.
std::string summary_json(const Deployment& d, const RunReport& r, const Json& extra = Json::object());
std::string summary_text(const Deployment& d, const RunReport& r);

}  // namespace sbw
