#pragma once
// The campaign's SQLite database (WAL mode). The only code that links SQLite.
// Schema (docs/campaigns.md):
//   campaign(key TEXT PRIMARY KEY, value TEXT)      name, file, hash, base, axes, variants, report axes
//   runs(scenario_hash TEXT PRIMARY KEY, run_index, variant, golden, repeat, seed, axis_<name>..., run_id,
//        verdict, outcome, failure_kind, stopped_by, message, steps_completed, <metrics>..., wall_seconds,
//        worker, shard, recording)
//   fault_windows(scenario_hash, fault, window, start, end, rms_error, max_abs_error, iae,
//                 max_funnel_ratio, violations, recovery_time; PRIMARY KEY (scenario_hash, fault, window))
// Each run is written in its own transaction; a run already stored (same
// scenario hash) is never written again, so resuming and merging neither
// repeat nor lose one.

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "campaign/campaign_file.h"
#include "campaign/run_record.h"

struct sqlite3;

namespace sbw::campaign {

class RunStore {
 public:
  // Opens (creating if needed) the database of campaign `c`; throws
  // std::runtime_error if it belongs to another campaign (another file hash).
  RunStore(const std::string& path, const CampaignSpec& c);
  // Opens an existing database as it is (merge, report).
  explicit RunStore(const std::string& path);
  ~RunStore();
  RunStore(const RunStore&) = delete;
  RunStore& operator=(const RunStore&) = delete;

  std::string campaign_value(const std::string& key) const;
  std::set<std::string> stored() const;
  // False if a run of that scenario hash is stored already.
  bool insert(const RunRecord& r);
  std::vector<RunRecord> runs() const;
  std::vector<std::string> axis_names() const;

  // Copies the campaign table of `other` into an empty store, or checks that
  // it is the same campaign; throws std::runtime_error naming the mismatch.
  void adopt_campaign_of(const RunStore& other, const std::string& other_name);

 private:
  void exec(const std::string& sql) const;
  void use_wal() const;
  void create_tables(const std::vector<std::string>& axes);
  sqlite3* db_ = nullptr;
  std::string path_;
};

}  // namespace sbw::campaign
