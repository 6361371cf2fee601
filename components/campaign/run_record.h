#pragma once
// What a campaign keeps of one run (one row of the store's `runs` table, and
// its fault windows).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "runtime/run_results.h"

namespace sbw::campaign {

struct RunRecord {
  std::string scenario_hash;  // 16 hex digits: the key
  int64_t index = 0;
  std::string variant;
  bool golden = false;
  int64_t repeat = 0;
  int64_t seed = 0;
  std::vector<double> point;  // axis values
  std::string run_id;
  // held, violated, diverged, failed (from the run), timeout (over the wall-time
  // limit), crashed (the worker died: a signal, an abort)
  std::string verdict;
  std::string outcome;  // completed, diverged, failed ("" if the run never reported)
  std::string failure_kind;
  std::string stopped_by;
  std::string message;
  int64_t steps_completed = 0;
  std::optional<RunMetrics> metrics;
  double wall_seconds = 0;
  int64_t worker = -1;
  std::string shard;      // "I/N" or ""
  std::string recording;  // directory of the kept recording, or ""
};

}  // namespace sbw::campaign
