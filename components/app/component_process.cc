#include "app/component_process.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <limits>

#include "app/exit_codes.h"
#include "app/graph_builder.h"
#include "app/live_status.h"
#include "app/process_planner.h"
#include "app/realtime_scheduling.h"
#include "app/timing_histograms.h"
#include "app/progress_observer.h"
#include "app/result_json.h"
#include "app/run.h"
#include "runtime/atomic_file.h"
#include "runtime/hashing.h"
#include "runtime/executor.h"

namespace sbw {
namespace {

using Clock = std::chrono::steady_clock;

void write_json(const std::string& path, const Json& j) { write_file_atomically(path, j.dump(2) + "\n"); }

}  // namespace

int run_component_process(const Deployment& deployment, const ComponentRegistry& components,
                          const TransportRegistry& transports, const ComponentProcessOptions& options) {
  const auto started = Clock::now();
  // This execution's identity: the launch's nonce mixed into the run id that
  // every sample header carries and every receiver checks.
  Deployment d = deployment;
  if (options.run_nonce != 0) d.run_id = mix64(deployment.run_id ^ options.run_nonce);
  const TransportType& transport_type = transports.of(d);
  if (!transport_type.connects_processes)
    throw ConfigError(fmt::format("{}: transport: '{}' cannot connect processes (use a transport that can: dds)",
                                  d.file, d.transport));
  const std::string self = process_of(d, options.name, options.is_process);
  check_wiring(d, components);  // the whole loop: every port wired, no same-step cycle anywhere
  ProcessAssignment assignment = plan_process(d, components, self);
  assignment.plan.realtime = d.mode == "realtime";
  assignment.plan.stop = options.stop;

  std::filesystem::create_directories(options.out_dir + "/" + kProcessDir);

  RunOutcome outcome;
  RunResults results;
  double step0_seconds = -1;
  double run_seconds = 0;
  TransportStats stats;
  std::map<std::string, ComponentTiming> timing;
  {
    std::unique_ptr<Transport> transport = transport_type.create(d, assignment.plan);
    // Ours, built exactly as in one process (remaps, the whole deployment's topics, faults).
    RunGraph graph(d, components, *transport, options.out_dir, self, assignment.remote, options.files);
    Executor& executor = graph.executor();
    ProgressObserver progress([&self](int64_t k, int64_t total) {
      spdlog::info("[{}] step {}/{} ({:.0f} %)", self, k, total,
                   100.0 * static_cast<double>(k) / static_cast<double>(total));
    });
    if (options.progress) executor.add_observer(&progress);
    // Real time: the launcher's status line reads this file (app/live_status.h).
    std::unique_ptr<LiveStatusWriter> status;
    if (d.mode == "realtime") {
      status = std::make_unique<LiveStatusWriter>(options.out_dir + "/" + kProcessDir + "/" + self + ".status", timing);
      executor.add_observer(status.get());
    }
    if (d.mode == "realtime") {  // the loop thread only: the transport's threads exist already
      try {
        for (const std::string& w : apply_scheduling(scheduling_of(d, self), self))
          spdlog::warn("[{}] real-time scheduling not applied: {}", self, w);
      } catch (const std::exception& e) {
        outcome = RunOutcome::failure(FailureKind::kStartup, -1, self, e.what());
      }
    }
    if (outcome.completed()) outcome = transport->connect();
    if (outcome.completed()) {
      step0_seconds = std::chrono::duration<double>(Clock::now() - started).count();
      const auto run_start = Clock::now();
      try {
        if (d.mode == "realtime") {
          RealtimeOptions rt;
          rt.start = transport->agree_start_time(0.3);
          // A release offset (realtime.offset_us): the smallest of the process's components.
          int64_t offset_us = std::numeric_limits<int64_t>::max();
          for (const ComponentSpec* c : d.members(self)) {
            rt.policies[c->name] = c->realtime;
            offset_us = std::min(offset_us, c->realtime.offset_us);
          }
          rt.start += std::chrono::microseconds(offset_us);
          outcome = executor.run_realtime(d.steps, rt, timing, options.stop);
        } else {
          outcome = executor.run(d.steps, options.stop);
        }
      } catch (const std::exception& e) {
        outcome = RunOutcome::failure(FailureKind::kStartup, -1, self, e.what());
        executor.run(0);  // finish(): close files
      }
      run_seconds = std::chrono::duration<double>(Clock::now() - run_start).count();
    } else {
      executor.run(0);  // finish(): close files
    }
    if (outcome.component.empty()) outcome.component = self;
    transport->finish(outcome);
    stats = transport->stats();
    results = graph.results();
  }

  Json j;
  j["process"] = self;
  j["components"] = assignment.components;
  write_outcome(j, outcome);
  j["steps_completed"] = outcome.steps_completed;
  j["rejected_samples"] = stats.rejected_samples;
  j["first_rejection"] = stats.first_rejection;
  if (!stats.middleware.empty()) j["dds_implementation"] = stats.middleware;
  if (stats.loop_resumes_on_receive >= 0) {
    j["loop_resumes"] = {{"on_receive_thread", stats.loop_resumes_on_receive},
                         {"on_loop_thread", stats.loop_resumes_on_loop_thread}};
  }
  j["seconds_to_step0"] = step0_seconds;
  j["run_seconds"] = run_seconds;  // from step 0 to the last step, before the drain
  j["wall_seconds"] = std::chrono::duration<double>(Clock::now() - started).count();
  j["results"] = results_json(results);
  // In real time a failed peer does not stop the run; say so in the result.
  if (outcome.completed() && !stats.peer_failure.empty()) j["peer_failure"] = stats.peer_failure;
  if (d.mode == "realtime")
    write_timing_histograms(options.out_dir + "/" + kProcessDir + "/" + self + ".timing.csv", timing);
  for (auto& [name, t] : timing) j["timing"][name] = timing_json(summarize(t));
  write_json(options.out_dir + "/" + kProcessDir + "/" + self + ".json", j);
  if (!outcome.completed()) spdlog::error("[{}] {}: {}", self, outcome_code_name(outcome.code), outcome.message);
  return exit_code_of(verdict_of(outcome, RunResults{}));
}

}  // namespace sbw
