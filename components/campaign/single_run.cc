#include "campaign/single_run.h"

#include <fmt/format.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "run/result_json.h"
#include "run/run.h"

namespace sbw::campaign {
namespace {

using Clock = std::chrono::steady_clock;

std::string hex(uint64_t v) { return fmt::format("{:016x}", v); }

Deployment deployment_of(const RunSpec& run, const RunContext& ctx) {
  return load_deployment(ctx.campaign->base, *ctx.registry, run.overrides);
}

void fill_outcome(RunRecord& r, const RunOutcome& o, const RunResults& results) {
  r.verdict = verdict_name(verdict_of(o, results));
  r.outcome = outcome_code_name(o.code);
  r.failure_kind = o.completed() ? "" : failure_kind_name(o.kind);
  r.stopped_by = o.component;
  r.message = o.message;
  r.steps_completed = o.steps_completed;
  r.metrics = results.metrics;
}

// transport: dds: the run as a launch of its own, on the worker's own domain;
// the golden trajectory written (`save_trajectory`) or compared with (`golden`)
// by its metrics component, as in a local run.
void launch_over_dds(RunRecord& r, const Deployment& d, const RunContext& ctx, const std::string& dir,
                     const std::string& save_trajectory, const std::string& golden) {
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/deployment.yaml";
  std::ofstream(file) << d.resolved_yaml;
  const std::string domain = std::to_string(ctx.campaign->dds_first_domain + ctx.worker);
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string log = dir + "/launch.log";
    std::freopen(log.c_str(), "w", stdout);
    std::freopen(log.c_str(), "a", stderr);
    std::vector<std::string> args = {ctx.executable, "launch", file, "--out", dir, "--domain-id", domain, "--quiet"};
    if (!save_trajectory.empty()) args.insert(args.end(), {"--save-trajectory", save_trajectory});
    if (!golden.empty()) args.insert(args.end(), {"--golden", golden});
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(ctx.executable.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);  // the coordinator's time limit kills this worker (and so the launch) if it hangs
  std::ifstream in(dir + "/summary.json");
  if (!in) {
    r.verdict = "failed";
    r.message = fmt::format("sbw launch wrote no summary (exit status {})", status);
    return;
  }
  const Json s = Json::parse(in, nullptr, false);
  if (s.is_discarded()) {
    r.verdict = "failed";
    r.message = "sbw launch wrote an unreadable summary";
    return;
  }
  RunResults results;
  if (s.contains("max_funnel_ratio")) results.metrics = read_metrics(s);
  RunOutcome o = read_outcome(s);
  o.steps_completed = s.value("steps_completed", int64_t{0});
  fill_outcome(r, o, results);
}

}  // namespace

std::string scenario_of(const RunSpec& run, const RunContext& ctx) {
  return hex(deployment_of(run, ctx).scenario_hash);
}

std::string golden_file(const RunContext& ctx, const std::string& golden_hash) {
  return ctx.out_dir + "/golden/" + golden_hash + ".trajectory";
}

Deployment load_run_deployment(const RunSpec& run, const RunContext& ctx) { return deployment_of(run, ctx); }

RunRecord execute_run(const RunSpec& run, const RunContext& ctx, const std::string& golden_hash) {
  return execute_run(run, deployment_of(run, ctx), ctx, golden_hash);
}

RunRecord execute_run(const RunSpec& run, const Deployment& d, const RunContext& ctx, const std::string& golden_hash) {
  const auto start = Clock::now();
  RunRecord r;
  r.scenario_hash = hex(d.scenario_hash);
  r.index = run.index;
  r.variant = run.variant;
  r.golden = run.golden;
  r.repeat = run.repeat;
  r.seed = d.seed;
  r.point = run.point;
  r.run_id = hex(d.run_id);
  r.worker = ctx.worker;
  r.shard = ctx.shard;
  const CampaignSpec& c = *ctx.campaign;
  const std::string recording_dir = ctx.out_dir + "/recordings/" + r.scenario_hash;
  std::string save_trajectory, golden;
  if (run.golden) {
    std::filesystem::create_directories(ctx.out_dir + "/golden");
    save_trajectory = golden_file(ctx, r.scenario_hash);
  } else if (!golden_hash.empty()) {
    golden = golden_file(ctx, golden_hash);
  }
  if (c.transport == "dds") {
    launch_over_dds(r, d, ctx, recording_dir, save_trajectory, golden);
    if (c.keep != CampaignSpec::Keep::kAll && !(c.keep == CampaignSpec::Keep::kFailures && r.verdict != "held"))
      std::filesystem::remove_all(recording_dir);
    else
      r.recording = recording_dir;
  } else {
    RunOptions options;
    if (!save_trajectory.empty()) options.files["save_trajectory"] = save_trajectory;
    if (!golden.empty()) options.files["golden"] = golden;
    if (c.keep == CampaignSpec::Keep::kAll) options.out_dir = recording_dir;
    RunReport report = run_deployment(d, *ctx.registry, options);
    fill_outcome(r, report.outcome, report.results);
    if (c.keep == CampaignSpec::Keep::kFailures && r.verdict != "held") {
      // The same run again, to files: lockstep gives the same bits.
      options.out_dir = recording_dir;
      options.files.erase("save_trajectory");
      run_deployment(d, *ctx.registry, options);
    }
    if (!options.out_dir.empty()) r.recording = recording_dir;
  }
  r.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return r;
}

std::string to_line(const RunRecord& r) {
  Json j;
  j["scenario_hash"] = r.scenario_hash;
  j["index"] = r.index;
  j["variant"] = r.variant;
  j["golden"] = r.golden;
  j["repeat"] = r.repeat;
  j["seed"] = r.seed;
  j["point"] = r.point;
  j["run_id"] = r.run_id;
  j["verdict"] = r.verdict;
  j["outcome"] = r.outcome;
  j["failure_kind"] = r.failure_kind;
  j["stopped_by"] = r.stopped_by;
  j["message"] = r.message;
  j["steps_completed"] = r.steps_completed;
  if (r.metrics) {
    Json m;
    write_metrics(m, *r.metrics);
    j["metrics"] = m;
  }
  j["wall_seconds"] = r.wall_seconds;
  j["worker"] = r.worker;
  j["shard"] = r.shard;
  j["recording"] = r.recording;
  return j.dump();
}

RunRecord from_line(const std::string& line) {
  const Json j = Json::parse(line);
  RunRecord r;
  r.scenario_hash = j.at("scenario_hash");
  r.index = j.at("index");
  r.variant = j.at("variant");
  r.golden = j.at("golden");
  r.repeat = j.at("repeat");
  r.seed = j.at("seed");
  r.point = j.at("point").get<std::vector<double>>();
  r.run_id = j.at("run_id");
  r.verdict = j.at("verdict");
  r.outcome = j.at("outcome");
  r.failure_kind = j.at("failure_kind");
  r.stopped_by = j.at("stopped_by");
  r.message = j.at("message");
  r.steps_completed = j.at("steps_completed");
  if (j.contains("metrics")) r.metrics = read_metrics(j.at("metrics"));
  r.wall_seconds = j.at("wall_seconds");
  r.worker = j.at("worker");
  r.shard = j.at("shard");
  r.recording = j.at("recording");
  return r;
}

}  // namespace sbw::campaign
