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

// Runs done / total, their verdicts so far (the words of the database and
// the report: held, violated, diverged, failed, timeout, crashed), ETA: a
// bar on a terminal, a line every 10 % (or 30 s) otherwise.
class Progress {
 public:
  Progress(int64_t total, bool enabled) : total_(total), enabled_(enabled), terminal_(isatty(2) != 0) {}
  void update(int64_t done, const std::map<std::string, int64_t>& verdicts, int64_t stored_before, bool final = false) {
    if (!enabled_) return;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    const int64_t ran = done - stored_before;
    const double eta = ran > 0 ? elapsed / static_cast<double>(ran) * static_cast<double>(total_ - done) : 0.0;
    const int percent = total_ > 0 ? static_cast<int>(100 * done / total_) : 100;
    if (final && done == last_done_) return;  // said already
    const std::string counts =
        verdict_counts(verdicts) + (stored_before > 0 ? fmt::format("; {} stored before", stored_before) : "");
    if (terminal_) {
      if (!final && std::chrono::duration<double>(Clock::now() - last_).count() < 0.2) return;
      const int width = 30, filled = total_ > 0 ? static_cast<int>(width * done / total_) : width;
      std::fprintf(stderr, "\r[%s%s] %lld/%lld runs (%s), ETA %s   ", std::string(filled, '#').c_str(),
                   std::string(width - filled, '.').c_str(), static_cast<long long>(done),
                   static_cast<long long>(total_), counts.c_str(), clock(eta).c_str());
      if (final) std::fprintf(stderr, "\n");
      last_done_ = done;
    } else {
      const bool step =
          percent / 10 != last_percent_ / 10 || std::chrono::duration<double>(Clock::now() - last_).count() > 30;
      if (!step && !final) return;
      std::fprintf(stderr, "campaign: %lld/%lld runs (%d %%): %s, ETA %s\n", static_cast<long long>(done),
                   static_cast<long long>(total_), percent, counts.c_str(), clock(eta).c_str());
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

std::string verdict_counts(const std::map<std::string, int64_t>& verdicts) {
  std::vector<std::pair<std::string, int64_t>> v(verdicts.begin(), verdicts.end());
  std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  std::string out;
  for (const auto& [verdict, n] : v) out += fmt::format("{}{} {}", out.empty() ? "" : ", ", n, verdict);
  return out.empty() ? "no run yet" : out;
}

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

namespace {

// The campaign's directory: a copy of its file (the first time), the database.
std::string prepare_campaign_directory(const CampaignSpec& c, const std::string& out_dir) {
  std::filesystem::create_directories(out_dir);
  const std::string copy = out_dir + "/campaign.yaml";
  if (!std::filesystem::exists(copy)) std::ofstream(copy) << c.text;
  return out_dir + "/" + kDatabaseFile;
}

int64_t worker_count(const CampaignSpec& c, const CampaignOptions& o) {
  int64_t workers = o.jobs > 0   ? o.jobs
                    : c.jobs > 0 ? c.jobs
                                 : std::max<int64_t>(1, std::thread::hardware_concurrency());
  if (c.transport == "dds") workers = std::min(workers, c.dds_max_parallel);
  return workers;
}

// One invocation of a campaign (or of its shard): which runs it dispatches,
// what a worker does with one, and what is stored of its result.
class CampaignRun {
 public:
  CampaignRun(const CampaignSpec& c, const ComponentRegistry& registry, const CampaignOptions& o, const std::string& db)
      : c_(c), runs_(expand(c, base_seed_of(c, registry))), mine_(shard_of(runs_, o.shard, o.shards)) {
    for (const RunSpec& r : mine_) own_.insert(r.index);
    ctx_.campaign = &c;
    ctx_.registry = &registry;
    ctx_.out_dir = o.out_dir;
    ctx_.executable = o.executable;
    ctx_.shard = o.shards > 1 ? fmt::format("{}/{}", o.shard, o.shards) : "";
    { stored_ = RunStore(db, c).stored(); }  // checks that DIR holds this campaign; closed before the fork
    find_goldens();
    for (const RunSpec& r : mine_)
      if (!r.golden) jobs_.push_back(r.index);
    report_.total = static_cast<int64_t>(mine_.size());
  }

  const std::vector<int64_t>& golden_jobs() const { return golden_jobs_; }
  const std::vector<int64_t>& jobs() const { return jobs_; }
  CampaignReport& report() { return report_; }

  // In a worker: runs job `job`, or says it is stored already ("skip HASH").
  std::string run_job(int64_t job, int64_t worker) const {
    const RunSpec& r = runs_[static_cast<std::size_t>(job)];
    RunContext ctx = ctx_;
    ctx.worker = worker;
    const Deployment d = load_run_deployment(r, ctx);
    const std::string hash = fmt::format("{:016x}", d.scenario_hash);
    if (stored_.count(hash) && !(r.golden && !std::filesystem::exists(golden_file(ctx_, hash)))) return "skip " + hash;
    auto g = golden_of_.find(r.variant);
    const std::string golden = !r.golden && c_.golden && g != golden_of_.end() ? g->second : "";
    return to_line(execute_run(r, d, ctx, golden));
  }

  // In the campaign's process: what a finished job leaves in the database and the report.
  void job_done(const JobResult& j, RunStore& store, Progress& progress) {
    const RunSpec& spec = runs_[static_cast<std::size_t>(j.job)];
    const bool keep = own_.count(spec.index) > 0;
    if (j.how == JobResult::How::kInterrupted) {
      report_.interrupted = true;
      return;  // not stored: the next invocation runs it
    }
    if (j.how == JobResult::How::kDone && j.result.rfind("skip ", 0) == 0) {
      if (keep) ++report_.already_stored, ++done_;
      progress.update(done_, report_.verdicts, report_.already_stored);
      return;
    }
    const RunRecord rec = record_of(j, spec);
    if (!keep) return;  // a golden of another shard, run for its trajectory only
    if (store.insert(rec)) {
      ++report_.ran;
      ++report_.verdicts[rec.verdict];
    } else {
      ++report_.already_stored;
    }
    ++done_;
    progress.update(done_, report_.verdicts, report_.already_stored);
  }

  // Goldens of this shard that were stored before and whose file existed were never dispatched.
  void count_undispatched_goldens(Progress& progress) {
    for (const RunSpec& r : mine_)
      if (r.golden && std::find(golden_jobs_.begin(), golden_jobs_.end(), r.index) == golden_jobs_.end())
        ++report_.already_stored, ++done_;
    progress.update(done_, report_.verdicts, report_.already_stored, true);
  }

 private:
  // Each variant's golden run: its hash, and whether its trajectory is still to be made.
  void find_goldens() {
    std::set<std::string> variants_here;
    for (const RunSpec& r : mine_) variants_here.insert(r.variant);
    for (const RunSpec& r : runs_) {
      if (!r.golden || !variants_here.count(r.variant)) continue;
      const std::string hash = scenario_of(r, ctx_);
      golden_of_[r.variant] = hash;
      const bool need_file = !std::filesystem::exists(golden_file(ctx_, hash));
      if (need_file || (own_.count(r.index) && !stored_.count(hash))) golden_jobs_.push_back(r.index);
    }
  }

  // A worker's report, or - crashed, timed out, or thrown before it could report - what the campaign knows of it.
  RunRecord record_of(const JobResult& j, const RunSpec& spec) const {
    if (j.how == JobResult::How::kDone && j.result.rfind("!", 0) != 0) return from_line(j.result);
    RunRecord rec;
    rec.index = spec.index;
    rec.variant = spec.variant;
    rec.golden = spec.golden;
    rec.repeat = spec.repeat;
    rec.seed = spec.seed;
    rec.point = spec.point;
    rec.scenario_hash = scenario_of(spec, ctx_);
    rec.verdict = j.how == JobResult::How::kCrashed   ? "crashed"
                  : j.how == JobResult::How::kTimeout ? "timeout"
                                                      : "failed";
    rec.message = j.how == JobResult::How::kDone ? j.result.substr(1) : j.why;
    rec.worker = j.worker;
    rec.shard = ctx_.shard;
    rec.wall_seconds = j.wall_seconds;
    return rec;
  }

  const CampaignSpec& c_;
  const std::vector<RunSpec> runs_;
  const std::vector<RunSpec> mine_;
  std::set<int64_t> own_;
  RunContext ctx_;
  std::set<std::string> stored_;
  std::map<std::string, std::string> golden_of_;  // variant -> golden scenario hash
  std::vector<int64_t> golden_jobs_, jobs_;
  CampaignReport report_;
  int64_t done_ = 0;
};

}  // namespace

CampaignReport run_campaign(const CampaignSpec& c, const ComponentRegistry& registry, const CampaignOptions& o) {
  const auto start = Clock::now();
  const std::string db = prepare_campaign_directory(c, o.out_dir);
  CampaignRun run(c, registry, o, db);
  Progress progress(run.report().total, o.progress);
  WorkerPool pool(worker_count(c, o), [&run](int64_t job, int64_t worker) { return run.run_job(job, worker); });
  RunStore store(db, c);
  auto on_done = [&](const JobResult& j) { run.job_done(j, store, progress); };
  pool.run(run.golden_jobs(), c.run_time_limit, on_done, o.stop);
  if (!run.report().interrupted) pool.run(run.jobs(), c.run_time_limit, on_done, o.stop);
  run.count_undispatched_goldens(progress);
  CampaignReport report = run.report();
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
    if (!std::filesystem::exists(path))
      throw ConfigError(path + ": no campaign database (each argument is the --out of one `sbw campaign --shard`)");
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
