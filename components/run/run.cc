#include "run/run.h"
#include "runtime/step_time.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <csignal>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>

#include "run/deployment_graph.h"
#include "run/output_directory.h"
#include "run/pacing_observer.h"
#include "host/realtime_scheduling.h"
#include "run/miss_log.h"
#include "run/timing_histograms.h"
#include "run/progress_observer.h"
#include "runtime/atomic_file.h"
#include "runtime/local_transport.h"

namespace sbw {
namespace {

void write_text_file(const std::string& path, const std::string& text) { write_file_atomically(path, text); }

}  // namespace

const RunMetrics& RunReport::metrics() const {
  if (!results.metrics) throw std::logic_error("the run has no metrics (no run_metrics component)");
  return *results.metrics;
}

std::chrono::steady_clock::time_point realtime_start_soon() {
  return std::chrono::steady_clock::now() + std::chrono::milliseconds(50);
}

void name_interruption(RunOutcome& outcome, const std::atomic<int>* stop_signal) {
  if (outcome.kind != FailureKind::kInterrupted || stop_signal == nullptr || stop_signal->load() == 0) return;
  const int sig = stop_signal->load();
  const std::string name = sig == SIGINT    ? "SIGINT"
                           : sig == SIGTERM ? "SIGTERM"
                           : sig == SIGHUP  ? "SIGHUP"
                                            : fmt::format("signal {}", sig);
  outcome.message =
      fmt::format("{}interrupted by {}", outcome.step >= 0 ? fmt::format("step {}: ", outcome.step) : "", name);
  outcome.component.clear();
}

std::vector<std::string> check_wiring(const Deployment& d, const ComponentRegistry& registry) {
  return DeploymentGraph(d, registry).order();
}

RunReport run_deployment(const Deployment& d, const ComponentRegistry& registry, const RunOptions& options) {
  // Built, and so checked, before the output directory is touched: a
  // configuration error leaves an earlier run's results as they were.
  DeploymentGraph deployment_graph(d, registry, BuildOptions{options.out_dir, options.files, ""});
  std::optional<OutputDirectory> out;
  if (!options.out_dir.empty()) {
    out.emplace(options.out_dir, "sbw run " + d.file);
    // Written first, so a failed run can still be repeated exactly.
    write_text_file(options.out_dir + "/" + kResolvedDeploymentFile, d.resolved_yaml);
  }
  LocalTransport transport;
  RunGraph graph(deployment_graph, transport);
  Executor& executor = graph.executor();
  ProgressObserver progress(options.progress);
  if (options.progress) executor.add_observer(&progress);
  PacingObserver pacing(d.period_ns, options.pace_rate);
  if (options.pace_rate > 0 && d.mode != "realtime") executor.add_observer(&pacing);
  RunReport report;
  report.order = executor.order();

  const auto start = std::chrono::steady_clock::now();
  bool scheduled = true;
  CpuLatencyRequest cpu_latency;  // held through the run: the host's CPUs' exit from idle
  if (d.mode == "realtime") {
    // The loop thread only (the recorder's writer thread exists already).
    try {
      const ThreadScheduling scheduling = scheduling_of(d, "");
      for (const std::string& w : apply_process_scheduling(scheduling, "run", cpu_latency))
        spdlog::warn("real-time scheduling not applied: {}", w);
    } catch (const std::exception& e) {
      report.outcome = RunOutcome::failure(FailureKind::kStartup, -1, "run", e.what());
      executor.run(0);  // finish(): close files
      scheduled = false;
    }
  }
  if (!scheduled) {
    // the run did not start: its files say why
  } else if (d.mode == "realtime") {
    RealtimeOptions rt;
    rt.start = realtime_start_soon();
    for (const ComponentSpec& c : d.components) rt.policies[c.name] = c.realtime;
    std::atomic<int64_t> pause_shift{0};  // one process: nobody else to tell
    if (deployment_pauses(d)) rt.pause_shift_ns = &pause_shift;
    std::map<std::string, ComponentTiming> timing;
    report.outcome = executor.run_realtime(d.steps, rt, timing, options.stop);
    report.realtime = true;
    write_timing_histograms(options.out_dir + "/timing.csv", timing);
    write_miss_log(options.out_dir + "/misses.csv", timing, rt.start, d.period_ns);
    for (auto& [name, t] : timing) report.timing[name] = summarize(t);
  } else {
    report.outcome = executor.run(d.steps, options.stop);
  }
  report.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report.simulated_seconds = seconds_of_ns(report.outcome.steps_completed * d.period_ns);
  report.real_time_factor = report.wall_seconds > 0 ? report.simulated_seconds / report.wall_seconds : 0.0;
  report.results = graph.results();
  name_interruption(report.outcome, options.stop_signal);
  if (out) {
    out->write_summary(summary_json(d, report));
  }
  return report;
}

std::string summary_json(const Deployment& d, const RunReport& r, const Json& extra) {
  Json j;
  j["deployment"] = d.name;
  j["deployment_file"] = d.file;
  j["deployment_hash"] = fmt::format("{:016x}", d.hash);
  j["scenario_hash"] = fmt::format("{:016x}", d.scenario_hash);
  j["seed"] = d.seed;
  j["verdict"] = verdict_name(r.verdict());
  write_outcome(j, r.outcome);
  j["steps_planned"] = d.steps;
  j["steps_completed"] = r.outcome.steps_completed;
  j["simulated_seconds"] = r.simulated_seconds;
  if (r.results.recording) j["rows_recorded"] = r.results.recording->rows;
  if (r.results.metrics) write_metrics(j, *r.results.metrics);
  if (!r.results.faults.empty()) j["faults"] = faults_json(r.results.faults);
  j["mode"] = d.mode;
  if (r.realtime || !r.timing.empty()) {
    Json rt;
    for (const auto& [name, t] : r.timing) rt[name] = timing_json(t);
    j["realtime"] = rt;
  }
  j["wall_seconds"] = r.wall_seconds;
  j["real_time_factor"] = r.real_time_factor;
  j["execution_order"] = r.order;
  for (const auto& [key, value] : extra.items()) j[key] = value;
  return j.dump(2) + "\n";
}

std::string summary_text(const Deployment& d, const RunReport& r) {
  std::string s = fmt::format("{}: {} after {} of {} steps ({:.3f} s simulated) in {:.1f} ms wall, {:.3g}x real time\n",
                              d.name, outcome_code_name(r.outcome.code), r.outcome.steps_completed, d.steps,
                              r.simulated_seconds, r.wall_seconds * 1e3, r.real_time_factor);
  if (!r.outcome.completed())
    s += r.outcome.component.empty() ? fmt::format("  stopped: {}\n", r.outcome.message)
                                     : fmt::format("  stopped by '{}': {}\n", r.outcome.component, r.outcome.message);
  if (r.foreign_samples_discarded > 0)
    s += fmt::format(
        "  discarded {} samples of another run where they arrived (another launch on this DDS domain, or "
        "forged: docs/security.md)\n",
        r.foreign_samples_discarded);
  if (r.results.recording && r.results.recording->rows != r.outcome.steps_completed)
    s += fmt::format("  recording: {} rows for {} steps{}\n", r.results.recording->rows, r.outcome.steps_completed,
                     r.realtime ? " (a real-time recorder writes a row once each of its inputs has delivered)" : "");
  if (r.results.metrics) {
    const RunMetrics& m = *r.results.metrics;
    s += fmt::format("  verdict: {} - funnel: max |chi_1|/mu = {:.4f}, violations = {}", verdict_name(r.verdict()),
                     m.max_funnel_ratio, m.funnel_violations);
    if (m.funnel_violations > 0) s += fmt::format(" (first at t = {:.4f} s)", m.first_violation_time);
    s += "\n";
    s += fmt::format("  tracking error: rms {:.3e} rad, max {:.3e} rad; ", m.rms_error, m.max_abs_error);
    s += m.last_time >= m.settle_time
             ? fmt::format("after settling (t >= {:g} s): rms {:.3e}, max {:.3e}\n", m.settle_time, m.rms_error_after,
                           m.max_abs_error_after)
             : fmt::format("after settling: none (the run ends before t = {:g} s)\n", m.settle_time);
    s += fmt::format("  peak |u_m| = {:.4g} N m\n", m.peak_abs_u_m);
    if (m.latency_us.count > 0)
      s +=
          fmt::format("  end-to-end latency sensor -> torque: p50 {:.0f} us, p99 {:.0f} us, max {:.0f} us ({} steps)\n",
                      m.latency_us.p50, m.latency_us.p99, m.latency_us.max, m.latency_us.count);
  }
  for (const auto& [name, t] : r.timing)
    s += fmt::format(
        "  {:15} misses {:5} overruns {:4} stale {:5}  compute p50/p99/max {:.0f}/{:.0f}/{:.0f} us  "
        "input age p50/p99/max {:.0f}/{:.0f}/{:.0f} us{}{}\n",
        name, t.deadline_misses, t.overruns, t.stale_steps, t.compute_us.p50, t.compute_us.p99, t.compute_us.max,
        t.input_age_us.p50, t.input_age_us.p99, t.input_age_us.max,
        // What realtime.delayed_wait_us turned from misses into on-time steps.
        t.delayed_inputs_waited > 0
            ? fmt::format("  (delayed input used though published after the release: {})", t.delayed_inputs_waited)
            : "",
        // realtime.pause_after_us: real time the run gave up rather than run steps late.
        t.pauses > 0 ? fmt::format("  (paused the run {} times, {:.1f} ms in all)", t.pauses,
                                   static_cast<double>(t.paused_ns) * 1e-6)
                     : "");
  return s;
}

}  // namespace sbw
