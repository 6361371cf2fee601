#pragma once
// `sbw campaign FILE --out DIR`: runs every run of a campaign (or of one
// shard of it) in a pool of worker processes, stores each in
// DIR/campaign.sqlite as it ends, and renders DIR/report.html. Killed and
// started again with the same command, it runs only what is not stored yet.
// `sbw campaign merge` joins the databases of shards; `sbw report DIR`
// renders the report again.

#include <atomic>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "campaign/campaign_file.h"
#include "runtime/registry.h"

namespace sbw::campaign {

struct CampaignOptions {
  std::string out_dir;
  int64_t jobs = 0;               // 0: the campaign's `jobs`, else the number of cores
  int64_t shard = 0, shards = 1;  // --shard I/N
  bool progress = true;
  const std::atomic<bool>* stop = nullptr;
  std::string executable;  // the sbw binary (transport: dds; the report)
  bool report = true;      // render report.html at the end
};

struct CampaignReport {
  int64_t total = 0;                        // runs of this shard
  int64_t already_stored = 0;               // found in the database at the start
  int64_t ran = 0;                          // run and stored now
  std::map<std::string, int64_t> verdicts;  // of the runs stored now
  bool interrupted = false;
  double wall_seconds = 0;
};

// Verdict counts, most first ("412 held, 188 diverged"); "no run yet" for none.
std::string verdict_counts(const std::map<std::string, int64_t>& verdicts);

// `sbw campaign FILE --dry-run`: the runs of the campaign (or of one shard),
// every run's deployment loaded and checked, nothing run or written.
struct CampaignPlan {
  int64_t total = 0;                           // runs of the whole campaign
  int64_t in_shard = 0;                        // runs of the asked shard
  int64_t golden = 0;                          // of which golden runs (whole campaign)
  int64_t points = 0;                          // points of the axes
  std::map<std::string, int64_t> per_variant;  // runs of each variant (whole campaign)
};
// Throws ConfigError naming the run (variant, point) whose deployment is wrong.
CampaignPlan check_campaign(const CampaignSpec& c, const ComponentRegistry& registry, int64_t shard = 0,
                            int64_t shards = 1);

inline constexpr const char* kDatabaseFile = "campaign.sqlite";

CampaignReport run_campaign(const CampaignSpec& c, const ComponentRegistry& registry, const CampaignOptions& options);

// Joins shard databases into `out_dir`'s (created if absent); refuses a shard
// of another campaign. Returns the number of runs added.
int64_t merge_shards(const std::string& out_dir, const std::vector<std::string>& shard_dirs);

// Renders DIR/report.html and DIR/runs.csv from DIR/campaign.sqlite
// (scripts/campaign_report.py, matplotlib). Throws std::runtime_error if it fails.
void render_report(const std::string& dir);

}  // namespace sbw::campaign
