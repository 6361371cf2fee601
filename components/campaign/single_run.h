#pragma once
// One run of a campaign, as a worker executes it: the base deployment with
// the run's overrides, in this process over the local transport (or, with
// `transport: dds`, as a `sbw launch` of its own on its own DDS domain), its
// verdict and metrics as a RunRecord.

#include <string>

#include "campaign/campaign_file.h"
#include "campaign/expansion.h"
#include "campaign/run_record.h"
#include "deployment/deployment.h"
#include "runtime/registry.h"

namespace sbw::campaign {

struct RunContext {
  const CampaignSpec* campaign = nullptr;
  const ComponentRegistry* registry = nullptr;
  std::string out_dir;     // the campaign's directory
  std::string executable;  // the sbw binary (transport: dds)
  int64_t worker = 0;
  std::string shard;  // "I/N" or ""
};

// The scenario hash of a run (16 hex digits), from its overrides.
std::string scenario_of(const RunSpec& run, const RunContext& ctx);

// Where the golden trajectory of `golden_hash` is kept.
std::string golden_file(const RunContext& ctx, const std::string& golden_hash);

// Runs it. `golden_hash`: the variant's golden run, whose trajectory it is
// compared with ("" = none); a golden run saves its own trajectory.
RunRecord execute_run(const RunSpec& run, const RunContext& ctx, const std::string& golden_hash);
// The same with its deployment already loaded (load_run_deployment).
RunRecord execute_run(const RunSpec& run, const Deployment& d, const RunContext& ctx, const std::string& golden_hash);
Deployment load_run_deployment(const RunSpec& run, const RunContext& ctx);

// A RunRecord to and from one line of text (between a worker and the coordinator).
std::string to_line(const RunRecord& r);
RunRecord from_line(const std::string& line);

}  // namespace sbw::campaign
