#include "launch/component_process.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <limits>

#include "run/exit_codes.h"
#include "run/deployment_graph.h"
#include "host/host_cpu.h"
#include "launch/live_status.h"
#include "launch/output_log.h"
#include "launch/pause_clock.h"
#include "launch/process_planner.h"
#include "host/realtime_scheduling.h"
#include "run/miss_log.h"
#include "run/pacing_observer.h"
#include "run/timing_histograms.h"
#include "run/progress_observer.h"
#include "launch/recorded_topics.h"
#include "run/result_json.h"
#include "run/run.h"
#include "runtime/atomic_file.h"
#include "runtime/hashing.h"
#include "runtime/executor.h"

namespace sbw {
namespace {

using Clock = std::chrono::steady_clock;

// A process's result is 1-2 kB; a larger one is written the ordinary way.
constexpr std::size_t kResultReserveBytes = 64 * 1024;

// What one process did, for its result file (DIR/processes/PROCESS.json).
struct ProcessRun {
  RunOutcome outcome;
  RunResults results;
  TransportStats stats;
  std::map<std::string, ComponentTiming> timing;
  SteadyClock::time_point release0{};  // of step 0, in real time: the miss log's clock
  double step0_seconds = -1;
  double run_seconds = 0;
  ProcessCpu run_cpu;            // user and system CPU of the whole process over run_seconds
  int held_cpu_latency_us = -1;  // realtime.cpu_dma_latency_us, if the request was held
};

// dds.observers: after_run - the others' logs, read as the steps go (bounded
// memory); in real time the run ends at the newest step logged (the others
// held to there). A log that cannot be read fails the process.
std::unique_ptr<StreamedTopics> open_logs(const Deployment& d, const std::string& out_dir, const std::string& self,
                                          int64_t& steps, RunOutcome& outcome) {
  try {
    const std::vector<std::string> logs = output_log_paths(d, out_dir);
    auto logged = std::make_unique<StreamedTopics>(logs);
    if (d.mode == "realtime") steps = std::min(steps, StreamedTopics::last_step(logs) + 1);
    return logged;
  } catch (const std::exception& e) {
    outcome = RunOutcome::failure(FailureKind::kStartup, -1, self,
                                  std::string("cannot read the processes' logs: ") + e.what());
    return std::make_unique<StreamedTopics>(std::vector<std::string>{});
  }
}

// The process's transport: the recorded logs after the run (a step a producer
// skipped holds its newest sample, as a live consumer would, and no step waits
// for the clock); else the deployment's, logging what after-run processes read.
std::unique_ptr<Transport> make_transport(const Deployment& d, const TransportType& type,
                                          const ProcessAssignment& assignment, const std::string& out_dir,
                                          StreamedTopics* logged, LoggingTransport*& log) {
  if (assignment.after_run) return std::make_unique<RecordedTransport>(*logged, /*realtime=*/d.mode == "realtime");
  std::unique_ptr<Transport> transport = type.create(d, assignment.plan);
  if (assignment.logged.empty()) return transport;
  auto logging = std::make_unique<LoggingTransport>(
      std::move(transport), output_log_path(out_dir, assignment.plan.self), assignment.logged, d.period_ns);
  log = logging.get();
  return logging;
}

// Real time: the deployment's scheduling on this (the loop) thread - the
// transport's threads exist already - and on the threads that run steps
// besides it (dds.step_on_receive: the receive thread of the sample the loop
// waited for): a chain's priorities are where its steps run. Memory is locked
// for the process already.
void apply_realtime_scheduling(const Deployment& d, const std::string& self, Transport& transport,
                               CpuLatencyRequest& cpu_latency, ProcessRun& run) {
  const ThreadScheduling scheduling = scheduling_of(d, self);
  try {
    for (const std::string& w : apply_process_scheduling(scheduling, self, cpu_latency))
      spdlog::warn("[{}] real-time scheduling not applied: {}", self, w);
    if (cpu_latency.held()) run.held_cpu_latency_us = scheduling.cpu_dma_latency_us;
  } catch (const std::exception& e) {
    run.outcome = RunOutcome::failure(FailureKind::kStartup, -1, self, e.what());
  }
  ThreadScheduling per_thread = scheduling;
  per_thread.lock_memory = per_thread.required = false;
  if (per_thread.any())
    transport.set_loop_thread_setup([per_thread, self] {
      for (const std::string& w : apply_scheduling(per_thread, self))
        spdlog::warn("[{}] real-time scheduling not applied to a receive thread: {}", self, w);
    });
}

// The real-time releases of this process: step 0 agreed with the peers, plus
// its release offset (realtime.offset_us: the smallest of its components');
// the pause clock every process follows (realtime.pause_after_us). After the
// run, on the logs, released at once step after step (the transport's
// sleeps return at once), with the inputs a live consumer would have had.
RealtimeOptions realtime_options(const Deployment& d, const ProcessAssignment& assignment, Transport& transport,
                                 const std::string& out_dir, std::unique_ptr<PauseClock>& pause_clock) {
  const std::string& self = assignment.plan.self;
  RealtimeOptions rt;
  rt.start = assignment.after_run ? SteadyClock::now() : transport.agree_start_time(0.3);
  int64_t offset_us = std::numeric_limits<int64_t>::max();
  for (const ComponentSpec* c : d.members(self)) {
    rt.policies[c->name] = c->realtime;
    offset_us = std::min(offset_us, c->realtime.offset_us);
  }
  if (!assignment.after_run) rt.start += std::chrono::microseconds(offset_us);
  if (!assignment.after_run && deployment_pauses(d)) {
    pause_clock = std::make_unique<PauseClock>(out_dir + "/" + kProcessDir + "/" + kPauseClockFile);
    rt.pause_shift_ns = pause_clock->shift_ns();
  }
  for (const TopicRoute& r : assignment.plan.routes)
    if (r.local_producer && !r.remote_readers.empty()) rt.topics_read_elsewhere.insert(r.topic);
  return rt;
}

// The steps, once the peers are there: lockstep or real time; the CPU and time they took.
void run_steps(const Deployment& d, const ProcessAssignment& assignment, Transport& transport, Executor& executor,
               const ComponentProcessOptions& options, int64_t steps, Clock::time_point started, ProcessRun& run) {
  run.step0_seconds = std::chrono::duration<double>(Clock::now() - started).count();
  const auto run_start = Clock::now();
  const ProcessCpu cpu_at_start = process_cpu_now();
  try {
    if (d.mode == "realtime") {
      std::unique_ptr<PauseClock> pause_clock;
      const RealtimeOptions rt = realtime_options(d, assignment, transport, options.out_dir, pause_clock);
      run.release0 = rt.start;
      run.outcome = executor.run_realtime(steps, rt, run.timing, options.stop);
      if (assignment.after_run) run.timing.clear();  // the replay's own timing says nothing about the run
    } else {
      run.outcome = executor.run(steps, options.stop);
    }
  } catch (const std::exception& e) {
    run.outcome = RunOutcome::failure(FailureKind::kStartup, -1, assignment.plan.self, e.what());
    executor.run(0);  // finish(): close files
  }
  run.run_seconds = std::chrono::duration<double>(Clock::now() - run_start).count();
  run.run_cpu = process_cpu_now() - cpu_at_start;
}

// Connects, runs, finishes: the transport and the graph live only for this.
void connect_and_run(const Deployment& d, DeploymentGraph& graph, const TransportType& transport_type,
                     const ProcessAssignment& assignment, const ComponentProcessOptions& options,
                     Clock::time_point started, ProcessRun& run) {
  const std::string& self = assignment.plan.self;
  const bool realtime = d.mode == "realtime" && !assignment.after_run;
  int64_t steps = d.steps;
  std::unique_ptr<StreamedTopics> logged;
  if (assignment.after_run) logged = open_logs(d, options.out_dir, self, steps, run.outcome);
  LoggingTransport* log = nullptr;
  std::unique_ptr<Transport> transport =
      make_transport(d, transport_type, assignment, options.out_dir, logged.get(), log);
  RunGraph run_graph(graph, *transport, assignment.remote);
  Executor& executor = run_graph.executor();
  ProgressObserver progress([&self](int64_t k, int64_t total) {
    spdlog::info("[{}] step {}/{} ({:.0f} %)", self, k, total,
                 100.0 * static_cast<double>(k) / static_cast<double>(total));
  });
  if (options.progress) executor.add_observer(&progress);
  PacingObserver pacing(d.period_ns, options.pace_rate);
  if (options.pace_rate > 0 && d.mode != "realtime" && !assignment.after_run) executor.add_observer(&pacing);
  // Real time: the launcher's status line reads this file (launch/live_status.h).
  std::unique_ptr<LiveStatusWriter> status;
  if (realtime) {
    status = std::make_unique<LiveStatusWriter>(process_file(options.out_dir, self, ".status"), run.timing);
    executor.add_observer(status.get());
  }
  CpuLatencyRequest cpu_latency;  // held through the run: the host's CPUs' exit from idle
  if (realtime) apply_realtime_scheduling(d, self, *transport, cpu_latency, run);
  if (run.outcome.completed()) run.outcome = transport->connect();
  if (run.outcome.completed())
    run_steps(d, assignment, *transport, executor, options, steps, started, run);
  else
    executor.run(0);  // finish(): close files
  if (run.outcome.component.empty()) run.outcome.component = self;
  transport->finish(run.outcome);
  if (log != nullptr && !log->error().empty() && run.outcome.completed())
    run.outcome = RunOutcome::failure(FailureKind::kFinishFailed, run.outcome.steps_completed, self, log->error());
  // A log that ends early ends the after-run process there: a consequence
  // of the producer's stop, not a cause.
  if (assignment.after_run && run.outcome.kind == FailureKind::kMissingInput) {
    run.outcome.kind = FailureKind::kPeerFailed;
    run.outcome.code = RunOutcome::Code::kFailed;
  }
  run.stats = transport->stats();
  run.results = run_graph.results();
}

// Real time: the timing distributions and the miss log, written first: one
// that cannot be written fails the process, and its result says which.
void write_timing_files(const Deployment& d, const std::string& out_dir, const std::string& self, ProcessRun& run) {
  try {
    write_timing_histograms(process_file(out_dir, self, ".timing.csv"), run.timing);
    write_miss_log(process_file(out_dir, self, ".misses.csv"), run.timing, run.release0, d.period_ns);
  } catch (const std::exception& e) {
    if (run.outcome.completed()) run.outcome = RunOutcome::failure(FailureKind::kFinishFailed, -1, self, e.what());
  }
}

// The result file's content (the launcher merges it: launch/result_merge.h).
Json result_of(const ProcessAssignment& assignment, ProcessRun& run, Clock::time_point started) {
  const TransportStats& stats = run.stats;
  Json j;
  j["process"] = assignment.plan.self;
  j["pid"] = static_cast<int64_t>(getpid());  // to tell its threads in a trace (scripts/attribute_misses.py)
  j["components"] = assignment.components;
  if (assignment.after_run) j["after_run"] = true;
  if (run.held_cpu_latency_us >= 0) j["cpu_dma_latency_us"] = run.held_cpu_latency_us;
  write_outcome(j, run.outcome);
  j["steps_completed"] = run.outcome.steps_completed;
  j["rejected_samples"] = stats.rejected_samples;
  j["first_rejection"] = stats.first_rejection;
  if (!stats.middleware.empty()) j["foreign_samples_discarded"] = stats.foreign_samples_discarded;
  if (!stats.middleware.empty()) j["dds_implementation"] = stats.middleware;
  if (stats.loop_resumes_on_receive >= 0) {
    j["loop_resumes"] = {{"on_receive_thread", stats.loop_resumes_on_receive},
                         {"on_loop_thread", stats.loop_resumes_on_loop_thread},
                         {"loop_thread_rearmed", stats.loop_thread_rearmed},
                         {"loop_thread_idle_wakeups", stats.loop_thread_idle_wakeups},
                         {"receive_threads", stats.loop_receive_threads},
                         {"scheduled_receive_threads", stats.loop_scheduled_receive_threads}};
  }
  if (stats.writes_throttled >= 0)
    j["writes_throttled"] = {{"writes", stats.writes_throttled}, {"seconds", stats.seconds_throttled}};
  if (stats.batched_samples >= 0)
    j["batched_writes"] = {{"samples", stats.batched_samples}, {"sends", stats.batch_sends}};
  j["seconds_to_step0"] = run.step0_seconds;
  j["run_seconds"] = run.run_seconds;  // from step 0 to the last step, before the drain
  j["run_cpu_seconds"] = {{"user", run.run_cpu.user_seconds},
                          {"system", run.run_cpu.system_seconds}};  // every thread's
  j["wall_seconds"] = std::chrono::duration<double>(Clock::now() - started).count();
  j["results"] = results_json(run.results);
  // In real time a failed peer does not stop the run; say so in the result.
  if (run.outcome.completed() && !stats.peer_failure.empty()) j["peer_failure"] = stats.peer_failure;
  for (auto& [name, t] : run.timing) j["timing"][name] = timing_json(summarize(t));  // summarize() sorts in place
  return j;
}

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
  // Every component of the run, built once: the whole loop's wiring is
  // checked (every port wired, no same-step cycle anywhere), this process
  // is planned from it and runs its own, as they would in one process.
  DeploymentGraph graph(d, components, BuildOptions{options.out_dir, options.files, self});
  ProcessAssignment assignment = plan_process(d, graph.topics(), self);
  assignment.plan.realtime = d.mode == "realtime";
  assignment.plan.stop = options.stop;

  std::filesystem::create_directories(options.out_dir + "/" + kProcessDir);
  // The result file's space, set aside now: a disk that fills up during the
  // run (with the recording, or this process's log) does not also lose the
  // result that names the file (runtime/atomic_file.h).
  ReservedFile result_file(process_file(options.out_dir, self, ".json"), kResultReserveBytes);
  ProcessRun run;
  connect_and_run(d, graph, transport_type, assignment, options, started, run);
  if (d.mode == "realtime" && !assignment.after_run) write_timing_files(d, options.out_dir, self, run);
  result_file.write(result_of(assignment, run, started).dump(2) + "\n");
  if (!run.outcome.completed())
    spdlog::error("[{}] {}: {}", self, outcome_code_name(run.outcome.code), run.outcome.message);
  return exit_code_of(verdict_of(run.outcome, RunResults{}));
}

}  // namespace sbw
