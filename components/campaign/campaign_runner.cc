#include "campaign/campaign_runner.h"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include "campaign/expansion.h"
#include "campaign/run_store.h"
#include "campaign/single_run.h"
#include "campaign/worker_pool.h"
#include "deployment/deployment.h"

namespace sbw::campaign {
namespace {

using Clock = std::chrono::steady_clock;

// Runs done / total, failures so far, ETA: a bar on a terminal, a line every
// 10 % (or 30 s) otherwise.
class Progress {
 public:
  Progress(int64_t total, bool enabled) : total_(total), enabled_(enabled), terminal_(isatty(2) != 0) {}
  void update(int64_t done, int64_t failed, bool final = false) {
    if (!enabled_) return;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    const double eta = done > 0 ? elapsed / static_cast<double>(done) * static_cast<double>(total_ - done) : 0.0;
    const int percent = total_ > 0 ? static_cast<int>(100 * done / total_) : 100;
    if (final && done == last_done_) return;  // said already
    if (terminal_) {
      if (!final && std::chrono::duration<double>(Clock::now() - last_).count() < 0.2) return;
      const int width = 30, filled = total_ > 0 ? static_cast<int>(width * done / total_) : width;
      std::fprintf(stderr, "\r[%s%s] %lld/%lld runs, %lld failed, ETA %s   ", std::string(filled, '#').c_str(),
                   std::string(width - filled, '.').c_str(), static_cast<long long>(done),
                   static_cast<long long>(total_), static_cast<long long>(failed), clock(eta).c_str());
      if (final) std::fprintf(stderr, "\n");
      last_done_ = done;
    } else {
      const bool step = percent / 10 != last_percent_ / 10 ||
                        std::chrono::duration<double>(Clock::now() - last_).count() > 30;
      if (!step && !final) return;
      std::fprintf(stderr, "campaign: %lld/%lld runs (%d %%), %lld failed, ETA %s\n", static_cast<long long>(done),
                   static_cast<long long>(total_), percent, static_cast<long long>(failed), clock(eta).c_str());
      last_percent_ = percent;
      last_done_ = done;
    }
    last_ = Clock::now();
  }

 private:
  static std::string clock(double s) {
    const auto t = static_cast<long long>(s + 0.5);
    return fmt::format("{}:{:02d}:{:02d}", t / 3600, static_cast<int>(t / 60 % 60), static_cast<int>(t % 60));
  }
  int64_t total_;
  bool enabled_, terminal_;
  Clock::time_point start_ = Clock::now(), last_ = Clock::now() - std::chrono::seconds(10);
  int last_percent_ = -1;
  int64_t last_done_ = -1;
};

bool is_failure(const std::string& verdict) { return verdict != "held" && verdict != "completed"; }

std::string scripts_dir() {
  if (const char* env = std::getenv("SBW_SCRIPTS_DIR")) return env;
  return SBW_SCRIPTS_DIR;
}

int64_t base_seed_of(const CampaignSpec& c, const ComponentRegistry& registry) {
  Overrides base_overrides = c.set;
  base_overrides.insert(base_overrides.end(), c.variants.front().overrides.begin(), c.variants.front().overrides.end());
  return load_deployment(c.base, registry, base_overrides).seed;
}

}  // namespace

CampaignPlan check_campaign(const CampaignSpec& c, const ComponentRegistry& registry, int64_t shard, int64_t shards) {
  const std::vector<RunSpec> runs = expand(c, base_seed_of(c, registry));
  CampaignPlan plan;
  plan.total = static_cast<int64_t>(runs.size());
  plan.in_shard = static_cast<int64_t>(shard_of(runs, shard, shards).size());
  plan.points = static_cast<int64_t>(axis_points(c).size());
  RunContext ctx;
  ctx.campaign = &c;
  ctx.registry = &registry;
  for (const RunSpec& r : runs) {
    plan.golden += r.golden ? 1 : 0;
    ++plan.per_variant[r.variant];
    try {
      load_run_deployment(r, ctx);
    } catch (const ConfigError& e) {
      std::string point;
      for (std::size_t i = 0; i < r.point.size() && i < c.axes.size(); ++i)
        point += fmt::format("{}{}={}", point.empty() ? "" : ", ", c.axes[i].name, r.point[i]);
      throw ConfigError(fmt::format("{}: run {} (variant {}{}{}): {}", c.file, r.index, r.variant,
                                    r.golden ? ", golden" : "", point.empty() ? "" : ", " + point, e.what()));
    }
  }
  return plan;
}

CampaignReport run_campaign(const CampaignSpec& c, const ComponentRegistry& registry, const CampaignOptions& o) {
  const auto start = Clock::now();
  std::filesystem::create_directories(o.out_dir);
  const std::string copy = o.out_dir + "/campaign.yaml";
  if (!std::filesystem::exists(copy)) std::ofstream(copy) << c.text;
  const std::string db = o.out_dir + "/" + kDatabaseFile;

  const std::vector<RunSpec> runs = expand(c, base_seed_of(c, registry));
  const std::vector<RunSpec> mine = shard_of(runs, o.shard, o.shards);
  std::set<int64_t> own;
  for (const RunSpec& r : mine) own.insert(r.index);

  RunContext ctx;
  ctx.campaign = &c;
  ctx.registry = &registry;
  ctx.out_dir = o.out_dir;
  ctx.executable = o.executable;
  ctx.shard = o.shards > 1 ? fmt::format("{}/{}", o.shard, o.shards) : "";

  std::set<std::string> stored;
  { stored = RunStore(db, c).stored(); }  // checks that DIR holds this campaign; closed before the fork

  // Each variant's golden run: its hash, and whether its trajectory is still to be made.
  std::map<std::string, std::string> golden_of;  // variant -> golden scenario hash
  std::vector<int64_t> golden_jobs;
  std::set<std::string> variants_here;
  for (const RunSpec& r : mine) variants_here.insert(r.variant);
  for (const RunSpec& r : runs) {
    if (!r.golden || !variants_here.count(r.variant)) continue;
    const std::string hash = scenario_of(r, ctx);
    golden_of[r.variant] = hash;
    const bool need_file = !std::filesystem::exists(golden_file(ctx, hash));
    if (need_file || (own.count(r.index) && !stored.count(hash))) golden_jobs.push_back(r.index);
  }
  std::vector<int64_t> jobs;
  for (const RunSpec& r : mine)
    if (!r.golden) jobs.push_back(r.index);

  int64_t workers = o.jobs > 0 ? o.jobs : c.jobs > 0 ? c.jobs : std::max<int64_t>(1, std::thread::hardware_concurrency());
  if (c.transport == "dds") workers = std::min(workers, c.dds_max_parallel);
  CampaignReport report;
  report.total = static_cast<int64_t>(mine.size());
  Progress progress(report.total, o.progress);
  int64_t done = 0, failed = 0;

  WorkerPool pool(workers, [&](int64_t job, int64_t worker) -> std::string {
    const RunSpec& r = runs[static_cast<std::size_t>(job)];
    RunContext mine_ctx = ctx;
    mine_ctx.worker = worker;
    const Deployment d = load_run_deployment(r, mine_ctx);
    const std::string hash = fmt::format("{:016x}", d.scenario_hash);
    if (stored.count(hash) && !(r.golden && !std::filesystem::exists(golden_file(ctx, hash)))) return "skip " + hash;
    auto g = golden_of.find(r.variant);
    const std::string golden = !r.golden && c.golden && g != golden_of.end() ? g->second : "";
    return to_line(execute_run(r, d, mine_ctx, golden));
  });
  RunStore store(db, c);
  auto on_done = [&](const JobResult& j) {
    const RunSpec& spec = runs[static_cast<std::size_t>(j.job)];
    const bool keep = own.count(spec.index) > 0;
    RunRecord rec;
    if (j.how == JobResult::How::kInterrupted) {
      report.interrupted = true;
      return;  // not stored: the next invocation runs it
    }
    if (j.how == JobResult::How::kDone && j.result.rfind("skip ", 0) == 0) {
      if (keep) ++report.already_stored, ++done;
      progress.update(done, failed);
      return;
    }
    if (j.how == JobResult::How::kDone && j.result.rfind("!", 0) != 0) {
      rec = from_line(j.result);
    } else {  // crashed, timed out, or threw before it could report
      rec.index = spec.index;
      rec.variant = spec.variant;
      rec.golden = spec.golden;
      rec.repeat = spec.repeat;
      rec.seed = spec.seed;
      rec.point = spec.point;
      rec.scenario_hash = scenario_of(spec, ctx);
      rec.verdict = j.how == JobResult::How::kCrashed ? "crashed" : j.how == JobResult::How::kTimeout ? "timeout" : "failed";
      rec.message = j.how == JobResult::How::kDone ? j.result.substr(1) : j.why;
      rec.worker = j.worker;
      rec.shard = ctx.shard;
      rec.wall_seconds = j.wall_seconds;
    }
    if (!keep) return;  // a golden of another shard, run for its trajectory only
    if (store.insert(rec)) {
      ++report.ran;
      ++report.verdicts[rec.verdict];
      if (is_failure(rec.verdict)) ++failed;
    } else {
      ++report.already_stored;
    }
    ++done;
    progress.update(done, failed);
  };
  pool.run(golden_jobs, c.run_time_limit, on_done, o.stop);
  if (!report.interrupted) pool.run(jobs, c.run_time_limit, on_done, o.stop);
  // Goldens of this shard that were stored before and whose file existed were never dispatched.
  for (const RunSpec& r : mine)
    if (r.golden && std::find(golden_jobs.begin(), golden_jobs.end(), r.index) == golden_jobs.end()) ++report.already_stored, ++done;
  progress.update(done, failed, true);
  report.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (o.report && !report.interrupted) render_report(o.out_dir);
  return report;
}

int64_t merge_shards(const std::string& out_dir, const std::vector<std::string>& shard_dirs) {
  std::filesystem::create_directories(out_dir);
  const std::string db = out_dir + "/" + kDatabaseFile;
  if (!std::filesystem::exists(db)) std::ofstream(db).close();  // an empty file: SQLite makes it a database
  RunStore target(db);
  int64_t added = 0;
  for (const std::string& dir : shard_dirs) {
    const std::string path = dir + "/" + kDatabaseFile;
    if (!std::filesystem::exists(path)) throw std::runtime_error(path + ": no campaign database");
    RunStore shard(path);
    target.adopt_campaign_of(shard, path);
    for (const RunRecord& r : shard.runs()) added += target.insert(r) ? 1 : 0;
  }
  const std::string copy = out_dir + "/campaign.yaml";
  if (!std::filesystem::exists(copy)) std::ofstream(copy) << target.campaign_value("text");
  return added;
}

void render_report(const std::string& dir) {
  const std::string cmd = fmt::format("/usr/bin/python3 '{}/campaign_report.py' '{}'", scripts_dir(), dir);
  if (std::system(cmd.c_str()) != 0) throw std::runtime_error("the report could not be rendered: " + cmd);
}

}  // namespace sbw::campaign
