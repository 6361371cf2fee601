#include "launch/launcher.h"

#include "launch/participant_ports.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include "launch/component_process.h"
#include "launch/domain_lock.h"
#include "launch/idle_ticker.h"
#include "host/host_measurement.h"
#include "launch/live_status.h"
#include "run/exit_codes.h"
#include "run/output_directory.h"
#include "launch/output_log.h"
#include "launch/pause_clock.h"
#include "launch/process_planner.h"
#include "launch/result_merge.h"
#include "launch/supervisor.h"
#include "recording/mcap_recovery.h"
#include "runtime/atomic_file.h"

namespace sbw {
namespace {

using Clock = std::chrono::steady_clock;


// A recorder whose process died (killed, crashed) leaves its MCAP recording
// cut back to its last complete chunk, without the summary that indexed
// readers (Foxglove) need: give it back now, or say how to later. A complete
// file costs a look at its last 8 bytes.
void recover_cut_recordings(const std::string& out_dir) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(out_dir, ec)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".mcap") continue;
    const std::string path = entry.path().string();
    try {
      const McapRecovery r = recover_mcap(path, path);
      if (!r.was_complete)
        spdlog::warn("[launch] {} was cut short (its recorder stopped before closing it); recovered with its "
                     "summary: {} messages",
                     path, r.messages);
    } catch (const std::exception& e) {
      spdlog::warn("[launch] {} was cut short and could not be recovered now ({}); `sbw recover {}` later", path,
                   e.what(), path);
    }
  }
}

}  // namespace

LaunchReport launch_deployment(const Deployment& d, const ComponentRegistry& components,
                               const TransportRegistry& transports, const LaunchOptions& options) {
  const TransportType& transport = transports.of(d);
  if (!transport.connects_processes)
    throw ConfigError(fmt::format("{}: transport: '{}' cannot connect processes; a multi-process launch needs one "
                                  "that can (dds)",
                                  d.file, d.transport));
  if (!options.host.empty() && d.find_host(options.host) == nullptr)
    throw ConfigError(fmt::format("{}: no host '{}' in hosts", d.file, options.host));
  // Every component built once, idle: the wiring checked, the topology to plan from.
  const DeploymentGraph graph(d, components);
  const std::vector<std::string>& order = graph.order();
  // dds.observers: after_run: these run once the others are done, on their logs.
  const DeploymentTopics& topics = graph.topics();
  const std::set<std::string> after_run = after_run_processes(d, topics);
  if (!after_run.empty()) {
    std::set<std::string> hosts;
    for (const ComponentSpec& c : d.components) hosts.insert(c.host);
    if (hosts.size() > 1)
      throw ConfigError(fmt::format("{}: dds.observers: after_run needs every process on one host (the after-run "
                                    "processes read the others' logs from one output directory); this run uses {}",
                                    d.file, fmt::join(hosts, ", ")));
  }
  // The process of the last component in execution order that runs live
  // (the sink: the recorder, typically) prints the run's progress; the others are quiet.
  std::string reporter;
  for (const std::string& c : order)
    if (!after_run.count(d.find(c)->process)) reporter = d.find(c)->process;
  const DomainLock domain(d.dds.domain_id, options.host, options.out_dir);
  check_participant_ports_free(d, participant_ids(d, topics), options.host);
  OutputDirectory out(options.out_dir, "sbw launch " + d.file);
  std::filesystem::remove_all(options.out_dir + "/" + kProcessDir);  // an earlier run's: never side by side
  std::filesystem::remove(options.out_dir + "/" + kHostCpuTimelineFile);
  std::filesystem::create_directories(options.out_dir + "/" + kProcessDir);
  if (d.mode == "realtime" && deployment_pauses(d))  // before any process maps it
    PauseClock::create(options.out_dir + "/" + kProcessDir + "/" + kPauseClockFile);
  const std::string resolved = options.out_dir + "/" + kResolvedDeploymentFile;
  write_file_atomically(resolved, d.resolved_yaml);

  uint64_t nonce = options.run_nonce;
  if (nonce == 0 && options.host.empty()) {
    std::random_device entropy;
    nonce = (static_cast<uint64_t>(entropy()) << 32 | entropy()) | 1;  // never 0
  }
  const auto start = Clock::now();
  std::string live_process;  // the first process with a recorder
  for (const ComponentSpec& c : d.components)
    if (c.type == "recorder" && live_process.empty()) live_process = c.process;
  if (!options.live.empty() && live_process.empty())
    throw ConfigError(fmt::format("--live: '{}' has no recorder component to serve the live view", d.name));
  if (!options.live.empty() && after_run.count(live_process))
    throw ConfigError(fmt::format("--live: the recorder's process '{}' runs after the run (dds.observers: "
                                  "after_run); for a live view set dds.observers=live",
                                  live_process));
  std::vector<ChildSpec> children, after_children;
  std::vector<std::string> result_files, after_result_files;
  // The trajectory files go to every process: the one with run_metrics uses them.
  std::vector<std::string> trajectory_args;
  if (!options.golden.empty()) trajectory_args.insert(trajectory_args.end(), {"--golden", options.golden});
  if (!options.save_trajectory.empty())
    trajectory_args.insert(trajectory_args.end(), {"--save-trajectory", options.save_trajectory});
  for (const std::string& process : d.processes()) {
    const std::vector<const ComponentSpec*> members = d.members(process);
    if (!options.host.empty() && members.front()->host != options.host) continue;
    if (after_run.count(process)) {
      after_children.push_back({process,
                                {options.executable, "process", process, "--deployment", resolved, "--out",
                                 options.out_dir, "--run-nonce", std::to_string(nonce), "--quiet"}});
      after_children.back().argv.insert(after_children.back().argv.end(), trajectory_args.begin(),
                                        trajectory_args.end());
      after_result_files.push_back(options.out_dir + "/" + kProcessDir + "/" + process + ".json");
      continue;
    }
    ChildSpec child{process,
                    {options.executable, "process", process, "--deployment", resolved, "--out", options.out_dir,
                     "--run-nonce", std::to_string(nonce)}};
    // On a terminal the live status line of a real-time run is the progress
    // (the reporter's progress lines would break it); in a log, both.
    const bool status_in_place = d.mode == "realtime" && options.status_line && ::isatty(STDERR_FILENO) == 1;
    if (process != reporter || status_in_place) child.argv.push_back("--quiet");
    child.argv.insert(child.argv.end(), trajectory_args.begin(), trajectory_args.end());
    if (!options.live.empty() && process == live_process) {
      child.argv.push_back("--live");
      child.argv.push_back(options.live);
    }
    children.push_back(child);
    result_files.push_back(options.out_dir + "/" + kProcessDir + "/" + process + ".json");
  }

  // After the first abnormal end, the others must stop on their own (they
  // notice the lost peer); past a grace period they are terminated, then killed.
  // Lockstep peers stop within input_timeout + lease of a failure; in real time
  // the survivors keep running (fail-safe) until the end of the run.
  SupervisionPolicy policy;
  policy.grace_seconds = d.dds.input_timeout + d.dds.effective_lease() + 5.0 + (d.mode == "realtime" ? d.duration : 0.0);
  policy.stop = options.stop;
  std::vector<std::string> local_processes;
  for (const ChildSpec& c : children) local_processes.push_back(c.name);
  LiveStatusPrinter status(options.out_dir + "/" + kProcessDir, local_processes, 1.0);
  HostMeasurement host({d.mode == "realtime", options.wakeup_probe, options.out_dir + "/" + kHostCpuTimelineFile,
                        options.out_dir + "/" + kWakeupProbeFile});
  const auto misses_so_far = [&status] { return status.deadline_misses(); };
  host.start();
  std::vector<ChildExit> exits;
  {
    // Real time: the status line and the host timeline on a thread the loop's threads preempt.
    std::optional<IdleTicker> ticker;
    if (d.mode == "realtime")
      ticker.emplace(
          [&status, &host, &misses_so_far, print = options.status_line] {
            if (print) status.tick();
            host.tick(misses_so_far);
          },
          std::chrono::milliseconds(20));
    exits = supervise(children, policy);
  }
  host.finish(misses_so_far);
  if (d.mode == "realtime" && options.status_line) status.finish();
  if (transport.cleanup) transport.cleanup(d, options.host.empty());
  if (!after_children.empty()) {
    // Not stopped by a stop request: they only read the logs, and record the steps that ran.
    std::vector<std::string> names;
    for (const ChildSpec& c : after_children) names.push_back(c.name);
    spdlog::info("[launch] the run is over; now {} on the processes' logs (dds.observers: after_run)",
                 fmt::join(names, ", "));
    SupervisionPolicy after_policy;
    after_policy.grace_seconds = 5.0;
    bool all_ok = true;
    for (const ChildExit& e : supervise(after_children, after_policy)) {
      all_ok &= e.ok();
      exits.push_back(e);
    }
    result_files.insert(result_files.end(), after_result_files.begin(), after_result_files.end());
    if (all_ok)  // the recording has them now; kept when something failed, to look at
      for (const std::string& process : d.processes()) {
        std::error_code ignored;
        std::filesystem::remove(output_log_path(options.out_dir, process), ignored);
      }
  }

  recover_cut_recordings(options.out_dir);
  MergedRun merged = merge_process_results(d, exits, result_files);
  LaunchReport report;
  report.run = merged.report;
  report.run.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  report.run.real_time_factor = report.run.wall_seconds > 0 ? report.run.simulated_seconds / report.run.wall_seconds : 0;
  report.launch_to_step0_seconds = merged.launch_to_step0_seconds;
  report.host = host.figures();
  Json extra;
  extra["transport"] = d.transport;
  extra["launch_to_step0_seconds"] = report.launch_to_step0_seconds;
  extra["foreign_samples_discarded"] = report.run.foreign_samples_discarded;
  extra["launcher_pid"] = static_cast<int64_t>(getpid());  // its threads in a trace (scripts/attribute_misses.py)
  extra["processes"] = merged.processes;
  host.add_to_summary(extra);
  out.write_summary(summary_json(d, report.run, extra));
  report.exit_code = exit_code_of(report.run.verdict());
  return report;
}

}  // namespace sbw
