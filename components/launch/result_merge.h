#pragma once
// Merging the per-process results of a distributed run into the report of
// the whole run: results and timing from whichever process measured them,
// and the outcome of the root cause - the process that stopped by itself
// (died, diverged, failed), not those that stopped because a peer did
// (their failure kinds say so: runtime/run_outcome.h).

#include <string>
#include <vector>

#include "run/result_json.h"
#include "run/run.h"
#include "launch/supervisor.h"
#include "deployment/deployment.h"

namespace sbw {

struct MergedRun {
  RunReport report;
  Json processes = Json::array();       // the per-process results, each with its exit
  double launch_to_step0_seconds = -1;  // slowest process
};

// `result_files[i]` is the result of `exits[i]` (it may be missing: the process died).
MergedRun merge_process_results(const Deployment& d, const std::vector<ChildExit>& exits,
                                const std::vector<std::string>& result_files);

}  // namespace sbw
