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
#include "dds/security_files.h"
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
        spdlog::warn(
            "[launch] {} was cut short (its recorder stopped before closing it); recovered with its "
            "summary: {} messages",
            path, r.messages);
    } catch (const std::exception& e) {
      spdlog::warn("[launch] {} was cut short and could not be recovered now ({}); `sbw recover {}` later", path,
                   e.what(), path);
    }
  }
}

// Everything a launch can refuse before it touches the output directory or
// starts a process: ConfigError, exit 2.
void check_launchable(const Deployment& d, const TransportType& transport, const LaunchOptions& options) {
  if (!transport.connects_processes)
    throw ConfigError(
        fmt::format("{}: transport: '{}' cannot connect processes; a multi-process launch needs one "
                    "that can (dds)",
                    d.file, d.transport));
  if (!options.host.empty() && d.find_host(options.host) == nullptr)
    throw ConfigError(fmt::format("{}: no host '{}' in hosts", d.file, options.host));
  if (!d.dds.security.enabled) return;
  // A secured run's files, before any process looks for them (each would fail on its own).
  const std::string& dir = d.dds.security.resolved_directory;
  const std::string remedy =
      fmt::format("create them with: sbw security init {} --set dds.security.directory={}", d.file, dir);
  if (!std::filesystem::is_directory(dir))
    throw ConfigError(fmt::format("{}: dds.security.directory: {} does not exist; {}", d.file, dir, remedy));
  for (const std::string& process : d.processes()) {
    if (!options.host.empty() && d.members(process).front()->host != options.host) continue;
    const SecurityFiles f = security_files(dir, process, d.dds.security.protection);
    for (const auto& [what, path] :
         {std::pair<const char*, const std::string*>{"the CA certificate", &f.ca_certificate},
          {"the governance document", &f.governance},
          {"the identity certificate", &f.certificate},
          {"the private key", &f.private_key},
          {"the permissions document", &f.permissions}})
      if (!std::filesystem::exists(*path))
        throw ConfigError(fmt::format("process '{}': {} {} is missing; {}", process, what, *path, remedy));
  }
}

// dds.observers: after_run - the after-run processes read the others' logs from one output directory.
void check_after_run_placement(const Deployment& d, const std::set<std::string>& after_run) {
  if (after_run.empty()) return;
  std::set<std::string> hosts;
  for (const ComponentSpec& c : d.components) hosts.insert(c.host);
  if (hosts.size() > 1)
    throw ConfigError(
        fmt::format("{}: dds.observers: after_run needs every process on one host (the after-run "
                    "processes read the others' logs from one output directory); this run uses {}",
                    d.file, fmt::join(hosts, ", ")));
}

// The process of the first recorder, which serves --live ("" without --live).
std::string live_view_process(const Deployment& d, const LaunchOptions& options,
                              const std::set<std::string>& after_run) {
  if (options.live.empty()) return "";
  std::string process;
  for (const ComponentSpec& c : d.components)
    if (c.type == "recorder" && process.empty()) process = c.process;
  if (process.empty())
    throw ConfigError(fmt::format("--live: '{}' has no recorder component to serve the live view", d.name));
  if (after_run.count(process))
    throw ConfigError(
        fmt::format("--live: the recorder's process '{}' runs after the run (dds.observers: "
                    "after_run); for a live view set dds.observers=live",
                    process));
  return process;
}

// The process of the last component in execution order that runs live (the
// sink: the recorder, typically): it prints the run's progress, the others are quiet.
std::string reporter_process(const Deployment& d, const std::vector<std::string>& order,
                             const std::set<std::string>& after_run) {
  std::string reporter;
  for (const std::string& c : order)
    if (!after_run.count(d.find(c)->process)) reporter = d.find(c)->process;
  return reporter;
}

// An earlier run's process files never sit beside this run's; returns the resolved deployment the processes load.
std::string prepare_output_directory(const Deployment& d, const std::string& out_dir) {
  std::filesystem::remove_all(out_dir + "/" + kProcessDir);
  std::filesystem::remove(out_dir + "/" + kHostCpuTimelineFile);
  std::filesystem::create_directories(out_dir + "/" + kProcessDir);
  if (d.mode == "realtime" && deployment_pauses(d))  // before any process maps it
    PauseClock::create(out_dir + "/" + kProcessDir + "/" + kPauseClockFile);
  const std::string resolved = out_dir + "/" + kResolvedDeploymentFile;
  write_file_atomically(resolved, d.resolved_yaml);
  return resolved;
}

// The run-id nonce of the children (launch/component_process.h): random for
// a launch of every process; with --host, the one given (the hosts of one run must agree).
uint64_t launch_nonce(const LaunchOptions& options) {
  if (options.run_nonce != 0 || !options.host.empty()) return options.run_nonce;
  std::random_device entropy;
  return (static_cast<uint64_t>(entropy()) << 32 | entropy()) | 1;  // never 0
}

// The processes a launch starts on this host: those on the network now, and
// the after-run ones later; each with the file of its result.
struct LaunchPlan {
  std::vector<ChildSpec> live, after;
  std::vector<std::string> live_results, after_results;
};

LaunchPlan plan_children(const Deployment& d, const LaunchOptions& options, const std::set<std::string>& after_run,
                         const std::string& reporter, const std::string& live_process, const std::string& resolved,
                         uint64_t nonce) {
  LaunchPlan plan;
  // The trajectory files go to every process: the one with run_metrics uses them.
  std::vector<std::string> trajectory_args;
  if (!options.golden.empty()) trajectory_args.insert(trajectory_args.end(), {"--golden", options.golden});
  if (!options.save_trajectory.empty())
    trajectory_args.insert(trajectory_args.end(), {"--save-trajectory", options.save_trajectory});
  // On a terminal the live status line of a real-time run is the progress
  // (the reporter's progress lines would break it); in a log, both.
  const bool status_in_place = d.mode == "realtime" && options.status_line && ::isatty(STDERR_FILENO) == 1;
  for (const std::string& process : d.processes()) {
    if (!options.host.empty() && d.members(process).front()->host != options.host) continue;
    ChildSpec child{process,
                    {options.executable, "process", process, "--deployment", resolved, "--out", options.out_dir,
                     "--run-nonce", std::to_string(nonce)}};
    const bool after = after_run.count(process) > 0;
    if (after || process != reporter || status_in_place) child.argv.push_back("--quiet");
    child.argv.insert(child.argv.end(), trajectory_args.begin(), trajectory_args.end());
    if (process == live_process)
      child.argv.insert(child.argv.end(),
                        {"--live", options.live, "--live-rate", fmt::format("{}", options.live_rate)});
    (after ? plan.after : plan.live).push_back(child);
    (after ? plan.after_results : plan.live_results).push_back(process_file(options.out_dir, process, ".json"));
  }
  return plan;
}

// After the first abnormal end, the others must stop on their own (they
// notice the lost peer); past a grace period they are terminated, then
// killed. Lockstep peers stop within input_timeout + lease of a failure; in
// real time the survivors keep running (fail-safe) until the end of the run.
SupervisionPolicy supervision_policy(const Deployment& d, const LaunchOptions& options) {
  SupervisionPolicy policy;
  policy.grace_seconds =
      d.dds.input_timeout + d.dds.effective_lease() + 5.0 + (d.mode == "realtime" ? d.duration : 0.0);
  policy.stop = options.stop;
  return policy;
}

// The processes on the network, to their end; in real time with the status
// line and the host's timeline on a thread the loop's threads preempt.
std::vector<ChildExit> supervise_live(const Deployment& d, const LaunchOptions& options, const LaunchPlan& plan,
                                      HostMeasurement& host) {
  std::vector<std::string> names;
  for (const ChildSpec& c : plan.live) names.push_back(c.name);
  LiveStatusPrinter status(options.out_dir + "/" + kProcessDir, names, 1.0);
  const auto misses_so_far = [&status] { return status.deadline_misses(); };
  host.start();
  std::vector<ChildExit> exits;
  {
    std::optional<IdleTicker> ticker;
    if (d.mode == "realtime")
      ticker.emplace(
          [&status, &host, &misses_so_far, print = options.status_line] {
            if (print) status.tick();
            host.tick(misses_so_far);
          },
          std::chrono::milliseconds(20));
    exits = supervise(plan.live, supervision_policy(d, options));
  }
  host.finish(misses_so_far);
  if (d.mode == "realtime" && options.status_line) status.finish();
  return exits;
}

// dds.observers: after_run - the observers on the processes' logs, once the
// run is over. Not stopped by a stop request: they only read the logs, and
// record the steps that ran. The logs go once the recording has them; kept
// when something failed, to look at.
void supervise_after_run(const Deployment& d, const LaunchOptions& options, const LaunchPlan& plan,
                         std::vector<ChildExit>& exits) {
  if (plan.after.empty()) return;
  std::vector<std::string> names;
  for (const ChildSpec& c : plan.after) names.push_back(c.name);
  spdlog::info("[launch] the run is over; now {} on the processes' logs (dds.observers: after_run)",
               fmt::join(names, ", "));
  SupervisionPolicy policy;
  policy.grace_seconds = 5.0;
  bool all_ok = true;
  for (const ChildExit& e : supervise(plan.after, policy)) {
    all_ok &= e.ok();
    exits.push_back(e);
  }
  if (!all_ok) return;
  for (const std::string& process : d.processes()) {
    std::error_code ignored;
    std::filesystem::remove(output_log_path(options.out_dir, process), ignored);
  }
}

// The merged result of the processes, written as summary.json.
LaunchReport report_of(const Deployment& d, const LaunchOptions& options, const std::vector<ChildExit>& exits,
                       const LaunchPlan& plan, const HostMeasurement& host, Clock::time_point start,
                       OutputDirectory& out) {
  std::vector<std::string> result_files = plan.live_results;
  result_files.insert(result_files.end(), plan.after_results.begin(), plan.after_results.end());
  MergedRun merged = merge_process_results(d, exits, result_files);
  LaunchReport report;
  report.run = merged.report;
  name_interruption(report.run.outcome, options.stop_signal);
  report.run.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  report.run.real_time_factor =
      report.run.wall_seconds > 0 ? report.run.simulated_seconds / report.run.wall_seconds : 0;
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

}  // namespace

LaunchReport launch_deployment(const Deployment& d, const ComponentRegistry& components,
                               const TransportRegistry& transports, const LaunchOptions& options) {
  const TransportType& transport = transports.of(d);
  check_launchable(d, transport, options);
  // Every component built once, idle: the wiring checked, the topology to plan from.
  const DeploymentGraph graph(d, components);
  const std::set<std::string> after_run = after_run_processes(d, graph.topics());
  check_after_run_placement(d, after_run);
  const std::string live_process = live_view_process(d, options, after_run);
  const DomainLock domain(d.dds.domain_id, options.host, options.out_dir);
  check_participant_ports_free(d, participant_ids(d, graph.topics()), options.host);

  if (options.announce)
    spdlog::info("launching '{}' ({} components, DDS domain {}) into {}", d.name, d.components.size(), d.dds.domain_id,
                 options.out_dir);
  OutputDirectory out(options.out_dir, "sbw launch " + d.file);
  const std::string resolved = prepare_output_directory(d, options.out_dir);
  const LaunchPlan plan = plan_children(d, options, after_run, reporter_process(d, graph.order(), after_run),
                                        live_process, resolved, launch_nonce(options));
  const auto start = Clock::now();
  HostMeasurement host({d.mode == "realtime", options.wakeup_probe, options.out_dir + "/" + kHostCpuTimelineFile,
                        options.out_dir + "/" + kWakeupProbeFile});
  std::vector<ChildExit> exits = supervise_live(d, options, plan, host);
  if (transport.cleanup) transport.cleanup(d, options.host.empty());
  supervise_after_run(d, options, plan, exits);
  recover_cut_recordings(options.out_dir);
  return report_of(d, options, exits, plan, host, start, out);
}

}  // namespace sbw
