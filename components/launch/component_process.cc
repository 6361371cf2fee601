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
  DeploymentGraph deployment_graph(d, components, BuildOptions{options.out_dir, options.files, self});
  ProcessAssignment assignment = plan_process(d, deployment_graph.topics(), self);
  assignment.plan.realtime = d.mode == "realtime";
  assignment.plan.stop = options.stop;

  std::filesystem::create_directories(options.out_dir + "/" + kProcessDir);
  // The result file's space, set aside now: a disk that fills up during the
  // run (with the recording, or this process's log) does not also lose the
  // result that names the file (runtime/atomic_file.h).
  ReservedFile result_file(options.out_dir + "/" + kProcessDir + "/" + self + ".json", kResultReserveBytes);

  RunResults results;
  double step0_seconds = -1;
  double run_seconds = 0;
  ProcessCpu run_cpu;  // user and system CPU of the whole process over run_seconds
  TransportStats stats;
  int held_cpu_latency_us = -1;  // realtime.cpu_dma_latency_us, if the request was held
  std::map<std::string, ComponentTiming> timing;
  SteadyClock::time_point release0{};  // of step 0, in real time: the miss log's clock
  // dds.observers: after_run: this process runs now, on the others' logs, as
  // fast as it goes; or it is on the network and logs what the after-run ones read.
  const bool after_run = assignment.after_run;
  const bool realtime = d.mode == "realtime" && !after_run;
  std::unique_ptr<StreamedTopics> logged;  // read as the steps go: bounded memory
  int64_t steps = d.steps;
  RunOutcome outcome;
  if (after_run) {
    try {
      const std::vector<std::string> logs = output_log_paths(d, options.out_dir);
      logged = std::make_unique<StreamedTopics>(logs);
      // Real time: up to the newest step logged (the others held to there).
      if (d.mode == "realtime") steps = std::min(steps, StreamedTopics::last_step(logs) + 1);
    } catch (const std::exception& e) {
      outcome = RunOutcome::failure(FailureKind::kStartup, -1, self,
                                    std::string("cannot read the processes' logs: ") + e.what());
      logged = std::make_unique<StreamedTopics>(std::vector<std::string>{});
    }
  }
  LoggingTransport* log = nullptr;
  {
    std::unique_ptr<Transport> transport;
    if (after_run) {
      // Real time: a step a producer skipped or never sent holds its newest
      // sample, as a live consumer would; and no step waits for the clock.
      transport = std::make_unique<RecordedTransport>(*logged, /*realtime=*/d.mode == "realtime");
    } else {
      transport = transport_type.create(d, assignment.plan);
      if (!assignment.logged.empty()) {
        auto logging = std::make_unique<LoggingTransport>(
            std::move(transport), output_log_path(options.out_dir, self), assignment.logged, d.period_ns);
        log = logging.get();
        transport = std::move(logging);
      }
    }
    RunGraph graph(deployment_graph, *transport, assignment.remote);
    Executor& executor = graph.executor();
    ProgressObserver progress([&self](int64_t k, int64_t total) {
      spdlog::info("[{}] step {}/{} ({:.0f} %)", self, k, total,
                   100.0 * static_cast<double>(k) / static_cast<double>(total));
    });
    if (options.progress) executor.add_observer(&progress);
    // Real time: the launcher's status line reads this file (launch/live_status.h).
    std::unique_ptr<LiveStatusWriter> status;
    if (realtime) {
      status = std::make_unique<LiveStatusWriter>(options.out_dir + "/" + kProcessDir + "/" + self + ".status", timing);
      executor.add_observer(status.get());
    }
    CpuLatencyRequest cpu_latency;  // held through the run: the host's CPUs' exit from idle
    if (realtime) {  // this (the loop) thread now: the transport's threads exist already
      const ThreadScheduling scheduling = scheduling_of(d, self);
      try {
        for (const std::string& w : apply_process_scheduling(scheduling, self, cpu_latency))
          spdlog::warn("[{}] real-time scheduling not applied: {}", self, w);
        if (cpu_latency.held()) held_cpu_latency_us = scheduling.cpu_dma_latency_us;
      } catch (const std::exception& e) {
        outcome = RunOutcome::failure(FailureKind::kStartup, -1, self, e.what());
      }
      // And the threads that run steps besides it (dds.step_on_receive: the
      // receive thread of the sample the loop waited for): a chain's priorities
      // are where its steps run. Memory is locked for the process already.
      ThreadScheduling per_thread = scheduling;
      per_thread.lock_memory = per_thread.required = false;
      if (per_thread.any())
        transport->set_loop_thread_setup([per_thread, self] {
          for (const std::string& w : apply_scheduling(per_thread, self))
            spdlog::warn("[{}] real-time scheduling not applied to a receive thread: {}", self, w);
        });
    }
    if (outcome.completed()) outcome = transport->connect();
    if (outcome.completed()) {
      step0_seconds = std::chrono::duration<double>(Clock::now() - started).count();
      const auto run_start = Clock::now();
      const ProcessCpu cpu_at_start = process_cpu_now();
      try {
        if (d.mode == "realtime") {
          RealtimeOptions rt;
          // After the run, on the logs: released at once, step after step
          // (the transport's sleeps return at once), with the inputs a live
          // consumer would have had - the newest sample, none before the first.
          rt.start = after_run ? SteadyClock::now() : transport->agree_start_time(0.3);
          // A release offset (realtime.offset_us): the smallest of the process's components.
          int64_t offset_us = std::numeric_limits<int64_t>::max();
          for (const ComponentSpec* c : d.members(self)) {
            rt.policies[c->name] = c->realtime;
            offset_us = std::min(offset_us, c->realtime.offset_us);
          }
          if (!after_run) rt.start += std::chrono::microseconds(offset_us);
          // Pauses (realtime.pause_after_us) move every process's releases; after the run there are none to follow.
          std::unique_ptr<PauseClock> pause_clock;
          if (!after_run && deployment_pauses(d)) {
            pause_clock = std::make_unique<PauseClock>(options.out_dir + "/" + kProcessDir + "/" + kPauseClockFile);
            rt.pause_shift_ns = pause_clock->shift_ns();
          }
          for (const TopicRoute& r : assignment.plan.routes)
            if (r.local_producer && !r.remote_readers.empty()) rt.topics_read_elsewhere.insert(r.topic);
          release0 = rt.start;
          outcome = executor.run_realtime(steps, rt, timing, options.stop);
          if (after_run) timing.clear();  // the replay's own timing says nothing about the run
        } else {
          outcome = executor.run(steps, options.stop);
        }
      } catch (const std::exception& e) {
        outcome = RunOutcome::failure(FailureKind::kStartup, -1, self, e.what());
        executor.run(0);  // finish(): close files
      }
      run_seconds = std::chrono::duration<double>(Clock::now() - run_start).count();
      run_cpu = process_cpu_now() - cpu_at_start;
    } else {
      executor.run(0);  // finish(): close files
    }
    if (outcome.component.empty()) outcome.component = self;
    transport->finish(outcome);
    if (log != nullptr && !log->error().empty() && outcome.completed())
      outcome = RunOutcome::failure(FailureKind::kFinishFailed, outcome.steps_completed, self, log->error());
    // A log that ends early ends the after-run process there: a consequence
    // of the producer's stop, not a cause.
    if (after_run && outcome.kind == FailureKind::kMissingInput) {
      outcome.kind = FailureKind::kPeerFailed;
      outcome.code = RunOutcome::Code::kFailed;
    }
    stats = transport->stats();
    results = graph.results();
  }

  // The timing files first: one that cannot be written fails the process, and the result says which.
  if (realtime) {
    try {
      write_timing_histograms(options.out_dir + "/" + kProcessDir + "/" + self + ".timing.csv", timing);
      write_miss_log(options.out_dir + "/" + kProcessDir + "/" + self + ".misses.csv", timing, release0, d.period_ns);
    } catch (const std::exception& e) {
      if (outcome.completed()) outcome = RunOutcome::failure(FailureKind::kFinishFailed, -1, self, e.what());
    }
  }
  Json j;
  j["process"] = self;
  j["pid"] = static_cast<int64_t>(getpid());  // to tell its threads in a trace (scripts/attribute_misses.py)
  j["components"] = assignment.components;
  if (after_run) j["after_run"] = true;
  if (held_cpu_latency_us >= 0) j["cpu_dma_latency_us"] = held_cpu_latency_us;
  write_outcome(j, outcome);
  j["steps_completed"] = outcome.steps_completed;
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
  j["seconds_to_step0"] = step0_seconds;
  j["run_seconds"] = run_seconds;  // from step 0 to the last step, before the drain
  j["run_cpu_seconds"] = {{"user", run_cpu.user_seconds}, {"system", run_cpu.system_seconds}};  // every thread's
  j["wall_seconds"] = std::chrono::duration<double>(Clock::now() - started).count();
  j["results"] = results_json(results);
  // In real time a failed peer does not stop the run; say so in the result.
  if (outcome.completed() && !stats.peer_failure.empty()) j["peer_failure"] = stats.peer_failure;
  for (auto& [name, t] : timing) j["timing"][name] = timing_json(summarize(t));
  result_file.write(j.dump(2) + "\n");
  if (!outcome.completed()) spdlog::error("[{}] {}: {}", self, outcome_code_name(outcome.code), outcome.message);
  return exit_code_of(verdict_of(outcome, RunResults{}));
}

}  // namespace sbw
