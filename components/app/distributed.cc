#include "app/distributed.h"

#include <fmt/format.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <thread>

#include "dds/dds_transport.h"
#include "recorder/recorder.h"
#include "runtime/executor.h"
#include "runtime/local_transport.h"

namespace sbw {
namespace {

using Clock = std::chrono::steady_clock;

int exit_code_of(RunOutcome::Code c) {
  return c == RunOutcome::Code::kCompleted ? 0 : c == RunOutcome::Code::kDiverged ? 3 : 4;
}

// Who produces and who reads each topic, over the whole deployment.
struct TopicMap {
  std::map<std::string, std::pair<std::string, int64_t>> producer;  // topic -> (component, every)
  std::map<std::string, std::set<std::string>> readers;           // topic -> components
  std::map<std::string, TopicKind> kind;
};

TopicMap map_topics(const Deployment& d) {
  TopicMap m;
  for (ScheduledComponent& sc : build_components(d, builtin_components(), "")) {
    const Component& c = *sc.component;
    for (const OutputPortBase* o : c.outputs()) {
      m.producer[o->topic()] = {c.name(), sc.every};
      m.kind[o->topic()] = o->kind();
    }
    for (const InputPortBase* i : c.inputs()) m.readers[i->topic()].insert(c.name());
  }
  return m;
}

nlohmann::json stats_json(const RunStatistics& s) {
  nlohmann::json j = {{"max_funnel_ratio", s.max_funnel_ratio},   {"funnel_violations", s.funnel_violations},
          {"first_violation_time", s.first_violation_time}, {"rms_error", s.rms_error},
          {"max_abs_error", s.max_abs_error},         {"rms_error_after", s.rms_error_after},
          {"max_abs_error_after", s.max_abs_error_after}, {"peak_abs_u_m", s.peak_abs_u_m},
          {"rows", s.rows},                           {"last_time", s.last_time},
          {"time_outside_funnel", s.time_outside_funnel}, {"control_energy", s.control_energy},
          {"chattering", s.chattering}};
  j["latency_us"] = {s.latency.p50, s.latency.p99, s.latency.max, s.latency.count};
  return j;
}

// A number of a process result; JSON writes NaN as null, which reads back as NaN.
double number(const nlohmann::json& j) { return j.is_number() ? j.get<double>() : std::nan(""); }

RunStatistics stats_from(const nlohmann::json& j) {
  RunStatistics s;
  s.max_funnel_ratio = number(j.at("max_funnel_ratio"));
  s.funnel_violations = j.at("funnel_violations");
  s.first_violation_time = number(j.at("first_violation_time"));
  s.rms_error = number(j.at("rms_error"));
  s.max_abs_error = number(j.at("max_abs_error"));
  s.rms_error_after = number(j.at("rms_error_after"));
  s.max_abs_error_after = number(j.at("max_abs_error_after"));
  s.peak_abs_u_m = number(j.at("peak_abs_u_m"));
  s.rows = j.at("rows");
  s.last_time = number(j.at("last_time"));
  s.time_outside_funnel = number(j.value("time_outside_funnel", nlohmann::json(0.0)));
  s.control_energy = number(j.value("control_energy", nlohmann::json(0.0)));
  s.chattering = number(j.value("chattering", nlohmann::json(0.0)));
  if (j.contains("latency_us")) {
    const auto& l = j.at("latency_us");
    s.latency = {number(l.at(0)), number(l.at(1)), number(l.at(2)), l.at(3).get<int64_t>()};
  }
  return s;
}

void write_json(const std::string& path, const nlohmann::json& j) {
  const std::string tmp = path + ".tmp";
  std::ofstream(tmp) << j.dump(2) << "\n";
  std::filesystem::rename(tmp, path);  // readers never see half a file
}

}  // namespace

// ---------------------------------------------------------------------------
std::string process_of(const Deployment& d, const std::string& component_or_process, bool is_process) {
  if (!is_process) {
    if (const ComponentSpec* c = d.find(component_or_process)) return c->process;
    std::vector<std::string> names;
    for (const ComponentSpec& c : d.components) names.push_back(c.name);
    throw ConfigError(fmt::format("{}: no component '{}' (components: {})", d.file, component_or_process,
                                  fmt::join(names, ", ")));
  }
  if (d.process_index(component_or_process) < 0)
    throw ConfigError(fmt::format("{}: no process '{}' (processes: {})", d.file, component_or_process,
                                  fmt::join(d.processes(), ", ")));
  return component_or_process;
}

int run_component_process(const Deployment& d, const ComponentProcessOptions& options) {
  const auto started = Clock::now();
  if (d.transport != "dds")
    throw ConfigError(fmt::format("{}: transport: must be dds to run components as processes, got '{}'", d.file,
                                  d.transport));
  const std::string self = process_of(d, options.name, options.is_process);
  check_wiring(d, builtin_components());  // the whole loop: every port wired, no same-step cycle anywhere
  const TopicMap topics = map_topics(d);
  std::map<std::string, std::string> process_of_component;
  for (const ComponentSpec& c : d.components) process_of_component[c.name] = c.process;

  std::filesystem::create_directories(options.out_dir + "/" + kProcessDir);
  Deployment only = d;  // build ours exactly as in one process (remaps included)
  only.components.clear();
  for (const ComponentSpec* c : d.members(self)) only.components.push_back(*c);
  std::vector<ScheduledComponent> mine = build_components(only, builtin_components(), options.out_dir);

  DdsProcessPlan plan;
  plan.self = self;
  plan.participant_id = d.process_index(self);
  plan.address = d.find_host(only.components.front().host)->address;
  plan.settings = d.dds;
  plan.run_id = d.run_id;
  plan.deployment_hash = d.hash;
  for (const std::string& p : d.processes())
    if (p != self) plan.peers.push_back({p, d.find_host(d.members(p).front()->host)->address, d.process_index(p)});
  std::map<std::string, RemoteProducer> remote;
  auto has_route = [&plan](const std::string& topic) {
    for (const DdsTopicRoute& r : plan.routes)
      if (r.topic == topic) return true;
    return false;
  };
  for (const ScheduledComponent& sc : mine)
    for (const OutputPortBase* o : sc.component->outputs()) {
      DdsTopicRoute r{o->topic(), o->kind(), true, {}, ""};
      std::set<std::string> reader_processes;
      if (topics.readers.count(o->topic()))
        for (const std::string& reader : topics.readers.at(o->topic()))
          if (process_of_component[reader] != self) reader_processes.insert(process_of_component[reader]);
      r.remote_readers.assign(reader_processes.begin(), reader_processes.end());
      plan.routes.push_back(r);
    }
  for (const ScheduledComponent& sc : mine)
    for (const InputPortBase* i : sc.component->inputs()) {
      const auto& [producer, every] = topics.producer.at(i->topic());
      if (process_of_component[producer] == self || has_route(i->topic())) continue;
      plan.routes.push_back({i->topic(), i->kind(), false, {}, producer});
      remote[i->topic()] = {producer, every};
    }
  bool has_recorder = false;
  for (const ScheduledComponent& sc : mine) has_recorder |= dynamic_cast<RecorderComponent*>(sc.component.get()) != nullptr;

  RunOutcome outcome;
  double step0_seconds = -1;
  double run_seconds = 0;
  int64_t rejected = 0;
  std::string rejection;
  RunStatistics stats;
  std::string write_error;
  std::map<std::string, ComponentTiming> timing;
  std::string peer_note;
  std::vector<std::string> member_names;
  for (const ComponentSpec& c : only.components) member_names.push_back(c.name);
  {
    DdsTransport transport(plan);
    transport.set_stop_flag(options.stop);
    transport.set_realtime(d.mode == "realtime");
    Executor executor(std::move(mine), transport, RunIdentity{d.run_id, d.hash, d.period_ns}, remote);
    try {
      transport.wait_for_peers();
      step0_seconds = std::chrono::duration<double>(Clock::now() - started).count();
      std::function<void(int64_t)> progress;
      if (options.progress)
        progress = [&](int64_t k) {
          spdlog::info("[{}] step {}/{} ({:.0f} %)", self, k, d.steps,
                       100.0 * static_cast<double>(k) / static_cast<double>(d.steps));
        };
      const auto run_start = Clock::now();
      struct RunTimer {
        Clock::time_point start;
        double& out;
        ~RunTimer() { out = std::chrono::duration<double>(Clock::now() - start).count(); }
      } timer{run_start, run_seconds};
      if (d.mode == "realtime") {
        RealtimeOptions rt;
        rt.start = transport.agree_start_time(0.3);
        for (const ComponentSpec& c : only.components) rt.policies[c.name] = c.realtime;
        outcome = executor.run_realtime(d.steps, rt, timing, progress, std::max<int64_t>(1, d.steps / 10), options.stop);
        // In real time a failed peer does not stop the run; say so in the result.
        if (outcome.completed() && !transport.peer_failure().empty()) peer_note = transport.peer_failure();
      } else {
        outcome = executor.run(d.steps, progress, std::max<int64_t>(1, d.steps / 10), options.stop);
      }
    } catch (const std::exception& e) {
      outcome = {RunOutcome::Code::kFailed, 0, self, e.what()};
      executor.run(0);  // finish(): close files
    }
    if (outcome.component.empty()) outcome.component = self;
    transport.finish(outcome);
    rejected = transport.rejected_samples();
    rejection = transport.first_rejection();
    for (const std::string& name : member_names)
      if (auto* rec = dynamic_cast<RecorderComponent*>(executor.find(name))) {
        stats = rec->statistics();
        write_error = rec->write_error();
      }
  }
  if (!write_error.empty() && outcome.completed())
    outcome = {RunOutcome::Code::kFailed, outcome.steps_completed, self, "recording: " + write_error};

  nlohmann::json j;
  j["process"] = self;
  j["components"] = member_names;
  j["outcome"] = outcome_code_name(outcome.code);
  j["stopped_by"] = outcome.component;
  j["steps_completed"] = outcome.steps_completed;
  j["message"] = outcome.message;
  j["rejected_samples"] = rejected;
  j["first_rejection"] = rejection;
  j["seconds_to_step0"] = step0_seconds;
  j["run_seconds"] = run_seconds;  // from step 0 to the last step, before the drain
  j["wall_seconds"] = std::chrono::duration<double>(Clock::now() - started).count();
  if (has_recorder) j["statistics"] = stats_json(stats);
  if (!peer_note.empty()) j["peer_failure"] = peer_note;
  for (auto& [name, t] : timing) {
    const TimingSummary ts = summarize(t);
    j["timing"][name] = {{"steps", ts.steps},
                         {"deadline_misses", ts.deadline_misses},
                         {"overruns", ts.overruns},
                         {"stale_steps", ts.stale_steps},
                         {"first_stale_input", t.first_stale},
                         {"compute_us", {ts.compute_us.p50, ts.compute_us.p99, ts.compute_us.max}},
                         {"input_age_us", {ts.input_age_us.p50, ts.input_age_us.p99, ts.input_age_us.max}}};
  }
  write_json(options.out_dir + "/" + kProcessDir + "/" + self + ".json", j);
  if (!outcome.completed()) spdlog::error("[{}] {}: {}", self, outcome_code_name(outcome.code), outcome.message);
  return exit_code_of(outcome.code);
}

// ---------------------------------------------------------------------------
namespace {

struct Child {
  std::string component;
  pid_t pid = -1;
  bool running = true;
  int status = 0;
};

pid_t spawn(const std::vector<std::string>& argv) {
  pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    std::fprintf(stderr, "exec %s failed: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  return pid;
}

std::string describe_exit(int status) {
  if (WIFSIGNALED(status)) return fmt::format("killed by signal {} ({})", WTERMSIG(status), strsignal(WTERMSIG(status)));
  return fmt::format("exit code {}", WEXITSTATUS(status));
}

}  // namespace

LaunchReport launch_deployment(const Deployment& d, const LaunchOptions& options) {
  if (d.transport != "dds")
    throw ConfigError(fmt::format("{}: transport: must be dds for a multi-process launch, got '{}'", d.file,
                                  d.transport));
  if (!options.host.empty() && d.find_host(options.host) == nullptr)
    throw ConfigError(fmt::format("{}: no host '{}' in hosts", d.file, options.host));
  check_wiring(d, builtin_components());
  std::filesystem::create_directories(options.out_dir);
  std::filesystem::remove_all(options.out_dir + "/" + kProcessDir);
  std::filesystem::create_directories(options.out_dir + "/" + kProcessDir);
  const std::string resolved = options.out_dir + "/" + kResolvedDeploymentFile;
  std::ofstream(resolved) << d.resolved_yaml;

  const auto start = Clock::now();
  std::vector<Child> children;
  for (const std::string& process : d.processes()) {
    const std::vector<const ComponentSpec*> members = d.members(process);
    if (!options.host.empty() && members.front()->host != options.host) continue;
    std::vector<std::string> argv = {options.executable, "process", process, "--deployment", resolved,
                                     "--out", options.out_dir};
    bool records = false;
    for (const ComponentSpec* c : members) records |= c->type == "recorder";
    if (!records) argv.push_back("--quiet");
    children.push_back({process, spawn(argv)});
  }

  // Wait for the children. After the first abnormal end, the others must stop
  // on their own (they notice the lost peer); past a grace period they are
  // terminated, then killed.
  // Lockstep peers stop within input_timeout + lease of a failure; in real time
  // the survivors keep running (fail-safe) until the end of the run.
  const double grace = d.dds.input_timeout + d.dds.lease_duration + 5.0 + (d.mode == "realtime" ? d.duration : 0.0);
  std::optional<Clock::time_point> first_failure;
  bool terminated = false, killed = false, forwarded = false;
  for (;;) {
    bool any_running = false;
    for (Child& ch : children) {
      if (!ch.running) continue;
      int status = 0;
      pid_t r = waitpid(ch.pid, &status, WNOHANG);
      if (r == ch.pid) {
        ch.running = false;
        ch.status = status;
        if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0) && !first_failure) first_failure = Clock::now();
      } else {
        any_running = true;
      }
    }
    if (!any_running) break;
    if (options.stop != nullptr && options.stop->load() && !forwarded) {
      for (Child& ch : children)
        if (ch.running) kill(ch.pid, SIGTERM);
      forwarded = true;
      first_failure = Clock::now();
    }
    if (first_failure) {
      const double waited = std::chrono::duration<double>(Clock::now() - *first_failure).count();
      if (waited > grace && !terminated) {
        for (Child& ch : children)
          if (ch.running) kill(ch.pid, SIGTERM);
        terminated = true;
      }
      if (waited > grace + 3.0 && !killed) {
        for (Child& ch : children)
          if (ch.running) kill(ch.pid, SIGKILL);
        killed = true;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // Shared-memory segments of killed processes stay behind otherwise.
  if (std::system("fastdds shm clean > /dev/null 2>&1") != 0) spdlog::warn("'fastdds shm clean' failed");
  if (options.host.empty()) remove_shared_memory_ports(d.dds.domain_id);  // every process of the run was ours

  // Merge the per-process results.
  LaunchReport report;
  RunReport& run = report.run;
  run.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  nlohmann::json processes = nlohmann::json::array();
  // The run's outcome is the root cause's: the process that stopped by itself
  // (diverged, failed, died), not those that stopped because a peer did.
  std::string root_cause_component, root_cause;
  RunOutcome::Code root_code = RunOutcome::Code::kCompleted;
  bool all_completed = true;
  int64_t steps = d.steps;
  auto is_consequence = [](const std::string& msg) {
    return msg.find("peer '") != std::string::npos || msg.find("is gone") != std::string::npos ||
           msg.find("nothing arrived") != std::string::npos;
  };
  for (const Child& ch : children) {
    const std::string path = options.out_dir + "/" + kProcessDir + "/" + ch.component + ".json";
    nlohmann::json p;
    const bool died = !std::filesystem::exists(path);
    if (died) {
      std::vector<std::string> names;
      for (const ComponentSpec* c : d.members(ch.component)) names.push_back(c->name);
      p = {{"process", ch.component}, {"components", names}, {"outcome", "failed"}, {"stopped_by", ch.component},
           {"steps_completed", 0}, {"message", "process " + describe_exit(ch.status) + " before writing its result"}};
    } else {
      p = nlohmann::json::parse(std::ifstream(path));
    }
    p["exit"] = describe_exit(ch.status);
    if (p.contains("statistics")) {
      run.stats = stats_from(p["statistics"]);
      run.has_stats = true;
    }
    if (p.contains("timing"))
      for (const auto& [name, t] : p["timing"].items()) {
        TimingSummary ts;
        ts.steps = t["steps"];
        ts.deadline_misses = t["deadline_misses"];
        ts.overruns = t["overruns"];
        ts.stale_steps = t["stale_steps"];
        ts.compute_us = {number(t["compute_us"][0]), number(t["compute_us"][1]), number(t["compute_us"][2]), ts.steps};
        ts.input_age_us = {number(t["input_age_us"][0]), number(t["input_age_us"][1]), number(t["input_age_us"][2]),
                           ts.steps};
        run.timing[name] = ts;
        run.realtime = true;
      }
    report.launch_to_step0_seconds = std::max(report.launch_to_step0_seconds, p.value("seconds_to_step0", -1.0));
    const RunOutcome::Code c = outcome_code_of(p.value("outcome", "failed"));
    if (!died) steps = std::min<int64_t>(steps, p.value("steps_completed", int64_t{0}));
    const std::string msg = p.value("message", "");
    if (c != RunOutcome::Code::kCompleted) {
      all_completed = false;
      // A process that died without a word outranks one that reported.
      const bool better = root_cause.empty() || (died && root_code != RunOutcome::Code::kFailed) ||
                          (died && is_consequence(root_cause));
      if ((died || !is_consequence(msg)) && better) {
        root_cause_component = p.value("stopped_by", ch.component);
        root_cause = msg;
        root_code = c;
      }
    }
    processes.push_back(p);
  }
  if (!all_completed && root_cause.empty()) {  // everyone blames a peer: take the first report
    for (const auto& p : processes)
      if (p.value("outcome", "") != "completed") {
        root_cause_component = p.value("stopped_by", p.value("process", ""));
        root_cause = p.value("message", "");
        root_code = RunOutcome::Code::kFailed;
        break;
      }
  }
  const RunOutcome::Code worst = all_completed ? RunOutcome::Code::kCompleted : root_code;
  if (run.has_stats) steps = std::min<int64_t>(steps, run.stats.rows);
  run.outcome = {worst, steps, all_completed ? "" : root_cause_component, root_cause};
  run.simulated_seconds = static_cast<double>(steps * d.period_ns) * 1e-9;
  run.real_time_factor = run.wall_seconds > 0 ? run.simulated_seconds / run.wall_seconds : 0;
  for (const ComponentSpec& c : d.components) run.order.push_back(c.name);

  nlohmann::ordered_json summary = nlohmann::ordered_json::parse(summary_json(d, run));
  summary["transport"] = "dds";
  summary["launch_to_step0_seconds"] = report.launch_to_step0_seconds;
  summary["processes"] = processes;
  write_json(options.out_dir + "/" + kSummaryFile, summary);
  report.exit_code = exit_code_of(worst);
  return report;
}

}  // namespace sbw
