#pragma once
// Running a deployment in one process: build the components, wire them over
// the local transport, run the lockstep executor, and write the results
// (resolved deployment, recording.csv, summary.json) into a directory.

#include <chrono>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "recorder/run_statistics.h"
#include "runtime/timing_summary.h"
#include "runtime/deployment.h"
#include "runtime/executor.h"

namespace sbw {

struct RunOptions {
  std::string out_dir;  // "" = write no files (benchmarks)
  // progress(steps_done, steps_total), called about every 10 % of the run.
  std::function<void(int64_t, int64_t)> progress;
};

struct RunReport {
  RunOutcome outcome;
  RunStatistics stats;
  bool has_stats = false;        // a recorder was part of the run
  double wall_seconds = 0;
  double real_time_factor = 0;   // simulated seconds per wall second
  std::vector<std::string> order;
  double simulated_seconds = 0;
  bool realtime = false;
  std::map<std::string, TimingSummary> timing;  // real-time mode, by component
};

// The release time of step 0 for a one-process real-time run: a little after now.
std::chrono::steady_clock::time_point realtime_start_soon();

// Builds every component of the deployment (with its remapped topics).
std::vector<ScheduledComponent> build_components(const Deployment& d, const ComponentRegistry& registry,
                                                 const std::string& out_dir);

// Builds and wires the components without running: the execution order.
std::vector<std::string> check_wiring(const Deployment& d, const ComponentRegistry& registry);

RunReport run_deployment(const Deployment& d, const ComponentRegistry& registry, const RunOptions& options);

// summary.json content, and the same summary in a few readable lines.
std::string summary_json(const Deployment& d, const RunReport& r);
std::string summary_text(const Deployment& d, const RunReport& r);

// Names of the files a run writes into its output directory.
inline constexpr const char* kResolvedDeploymentFile = "deployment.resolved.yaml";
inline constexpr const char* kSummaryFile = "summary.json";

}  // namespace sbw
