// Campaigns: the runs a campaign file expands to, located errors, a run that
// crashes, hangs or diverges next to runs that complete, kill and resume.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "campaign/campaign_file.h"
#include "campaign/campaign_runner.h"
#include "campaign/expansion.h"
#include "campaign/run_store.h"
#include "extension/misbehaving.h"
#include "test_support/deployments.h"
#include "test_support/processes.h"

namespace sbw {
namespace {

using campaign::CampaignSpec;

std::string write_campaign(const std::string& dir, const std::string& body) {
  const std::string path = dir + "/campaign.yaml";
  std::ofstream(path) << "base: " << testing::repo_deployment_path("paper.yaml") << "\n" << body;
  return path;
}

std::string error_of(const std::string& body) {
  const std::string dir = testing::make_temp_dir("campaign_error");
  try {
    campaign::load_campaign(write_campaign(dir, body), builtin_components());
  } catch (const ConfigError& e) {
    std::filesystem::remove_all(dir);
    return e.what();
  }
  std::filesystem::remove_all(dir);
  return "(no error)";
}

CampaignSpec spec_of(const std::string& body) {
  const std::string dir = testing::make_temp_dir("campaign_spec");
  CampaignSpec c = campaign::load_campaign(write_campaign(dir, body), builtin_components());
  std::filesystem::remove_all(dir);
  return c;
}

// --- expansion, sampling, seeding -------------------------------------------------------

TEST(CampaignExpansion, TheGridIsTheProductOfTheAxesFirstAxisSlowest) {
  const CampaignSpec c = spec_of(
      "axes:\n"
      "  eta: {path: faults.paper.params.eta, linear: {from: 0.2, to: 1.0, count: 5}}\n"
      "  u_k: {path: faults.paper.params.u_k, values: [0, 10]}\n"
      "  noise: {path: components.sensor.params.noise_std, log: {from: 1e-4, to: 1e-2, count: 3}}\n");
  const auto points = campaign::axis_points(c);
  ASSERT_EQ(points.size(), 5u * 2u * 3u);
  EXPECT_EQ(points.front(), (std::vector<double>{0.2, 0.0, 1e-4})) << "the ends exactly as written";
  EXPECT_EQ(points[1][0], 0.2);
  EXPECT_DOUBLE_EQ(points[1][2], 1e-3) << "log steps: a decade";
  EXPECT_DOUBLE_EQ(points.back()[0], 1.0);
  EXPECT_DOUBLE_EQ(points.back()[2], 1e-2);
  EXPECT_NEAR(points[6][0], 0.4, 1e-15) << "linear steps of 0.2";
}

TEST(CampaignExpansion, GoldenRunsComeFirstPerVariantAndRepeatsShareSeedsAcrossVariants) {
  const CampaignSpec c = spec_of(
      "variants: {a: {}, b: {components.controller.params.k_psi: 0.04}}\n"
      "axes: {u_k: {path: faults.paper.params.u_k, values: [0, 10]}}\n"
      "repeat: 3\n");
  const auto runs = campaign::expand(c, 1);
  ASSERT_EQ(runs.size(), 2u * (1 + 2 * 3));
  EXPECT_TRUE(runs[0].golden);
  EXPECT_EQ(runs[0].variant, "a");
  EXPECT_EQ(runs[0].overrides.back().path, "faults");
  EXPECT_EQ(runs[0].overrides.back().value, "{}") << "golden: no faults";
  EXPECT_TRUE(runs[7].golden);
  EXPECT_EQ(runs[7].variant, "b");
  std::set<int64_t> seeds;
  for (int r = 0; r < 3; ++r) {
    EXPECT_EQ(runs[1 + r].seed, runs[8 + r].seed) << "the same seed for repeat " << r << " in both variants";
    seeds.insert(runs[1 + r].seed);
  }
  EXPECT_EQ(runs[1].seed, 1) << "repeat 0 keeps the deployment's seed";
  EXPECT_EQ(seeds.size(), 3u) << "derived seeds differ";
  for (std::size_t i = 0; i < runs.size(); ++i) EXPECT_EQ(runs[i].index, static_cast<int64_t>(i));
}

TEST(CampaignExpansion, RandomAndLatinHypercubeSamplesAreSeeded) {
  const std::string axes =
      "axes:\n  eta: {path: faults.paper.params.eta, range: {from: 0.1, to: 1.0}}\n"
      "  u_k: {path: faults.paper.params.u_k, range: {from: 1, to: 100, scale: log}}\n";
  const auto lhs = campaign::axis_points(spec_of(axes + "sampling: {latin_hypercube: {count: 20, seed: 4}}\n"));
  ASSERT_EQ(lhs.size(), 20u);
  EXPECT_EQ(lhs, campaign::axis_points(spec_of(axes + "sampling: {latin_hypercube: {count: 20, seed: 4}}\n")));
  EXPECT_NE(lhs, campaign::axis_points(spec_of(axes + "sampling: {latin_hypercube: {count: 20, seed: 5}}\n")));
  // One point in each of the 20 strata of every axis (the log axis: strata in log space).
  std::set<int> eta_strata, u_strata;
  for (const auto& p : lhs) {
    eta_strata.insert(static_cast<int>((p[0] - 0.1) / 0.9 * 20));
    u_strata.insert(static_cast<int>(std::log(p[1]) / std::log(100.0) * 20));
    EXPECT_GE(p[1], 1.0);
    EXPECT_LE(p[1], 100.0);
  }
  EXPECT_EQ(eta_strata.size(), 20u);
  EXPECT_EQ(u_strata.size(), 20u);
  const auto rnd = campaign::axis_points(spec_of(axes + "sampling: {random: {count: 50, seed: 1}}\n"));
  ASSERT_EQ(rnd.size(), 50u);
  for (const auto& p : rnd) {
    EXPECT_GE(p[0], 0.1);
    EXPECT_LT(p[0], 1.0);
  }
  EXPECT_EQ(rnd, campaign::axis_points(spec_of(axes + "sampling: {random: {count: 50, seed: 1}}\n")));
}

TEST(CampaignExpansion, ShardsPartitionTheRuns) {
  const CampaignSpec c = spec_of("axes: {u_k: {path: faults.paper.params.u_k, values: [0, 1, 2, 3, 4, 5, 6]}}\n");
  const auto runs = campaign::expand(c, 1);
  std::multiset<int64_t> seen;
  for (int s = 0; s < 3; ++s)
    for (const auto& r : campaign::shard_of(runs, s, 3)) seen.insert(r.index);
  EXPECT_EQ(seen.size(), runs.size());
  EXPECT_EQ(std::set<int64_t>(seen.begin(), seen.end()).size(), runs.size()) << "each run in exactly one shard";
}

// --- located errors -----------------------------------------------------------------------

TEST(CampaignErrors, NameTheFileTheLineAndTheKey) {
  std::string e = error_of("axes:\n  eta: {path: faults.paper.params.etta, values: [0.5]}\n");
  EXPECT_NE(e.find("campaign.yaml:3 (axes.eta.path): faults.paper.params.etta: unknown key (known keys here: eta, "
                   "u_k)"),
            std::string::npos)
      << e;
  e = error_of("variants:\n  x: {components.controller.params.fault_compensaton: false}\n");
  EXPECT_NE(e.find("campaign.yaml:3 (variants.x.components.controller.params.fault_compensaton): "
                   "components.controller.params.fault_compensaton: unknown key"),
            std::string::npos)
      << e;
  e = error_of("repeat: 0\n");
  EXPECT_NE(e.find("campaign.yaml:2: repeat: must be >= 1, got 0"), std::string::npos) << e;
  e = error_of("keep: everything\n");
  EXPECT_NE(e.find("campaign.yaml:2: keep: must be one of [metrics, failures, all], got 'everything'"),
            std::string::npos)
      << e;
  e = error_of("axes:\n  eta: {path: faults.paper.params.eta, range: {from: 0.1, to: 1}}\n");
  EXPECT_NE(e.find("campaign.yaml:3: axes.eta: a range has no grid"), std::string::npos) << e;
  e = error_of("sampling: sometimes\n");
  EXPECT_NE(e.find("campaign.yaml:2: sampling: must be grid"), std::string::npos) << e;
  e = error_of("axes:\n  eta: {path: faults.paper.params.eta, values: [0.5]}\nreport: {x: eta, y: speed}\n");
  EXPECT_NE(e.find("report: no axis 'speed'"), std::string::npos) << e;
  e = error_of("axes:\n  eta: {path: faults.paper.params.eta, values: [1.5]}\n");
  EXPECT_NE(e.find("(axes.eta.path): faults.paper.params.eta: must be in (0, 1], got 1.5"), std::string::npos) << e;
}

// --- verdicts of runs that crash, hang and diverge --------------------------------------

TEST(CampaignRunner, ACrashAHangAndADivergenceEachGetTheirVerdictWhileTheOthersComplete) {
  ComponentRegistry registry = builtin_components();
  registry.add<sbw_ext::Misbehaving>("misbehaving", "aborts or hangs at a step (test)");
  const std::string dir = testing::make_temp_dir("campaign_verdicts");
  const std::string file =
      write_campaign(dir,
                     "set: {duration: 1.0, components.plant.params.substeps: 5}\n"
                     "variants:\n"
                     "  fine: {}\n"
                     "  crash: {components.bug: {type: misbehaving, params: {at: 300, how: crash}}}\n"
                     "  hang: {components.bug: {type: misbehaving, params: {at: 300, how: hang}}}\n"
                     "  diverge: {components.controller.params.k_psi: 2.5, duration: 8.0}\n"
                     "axes: {u_k: {path: faults.paper.params.u_k, values: [0, 5]}}\n"
                     "golden: false\n"
                     "run_time_limit: 3\n");
  const CampaignSpec c = campaign::load_campaign(file, registry);
  campaign::CampaignOptions o;
  o.out_dir = dir + "/out";
  o.jobs = 2;
  o.progress = false;
  o.report = false;
  const campaign::CampaignReport r = campaign::run_campaign(c, registry, o);
  EXPECT_EQ(r.total, 8);
  EXPECT_EQ(r.ran, 8);
  std::map<std::string, std::vector<std::string>> by_variant;
  campaign::RunStore store(o.out_dir + "/" + campaign::kDatabaseFile);
  for (const auto& run : store.runs()) by_variant[run.variant].push_back(run.verdict);
  EXPECT_EQ(by_variant["fine"], (std::vector<std::string>{"held", "held"}));
  EXPECT_EQ(by_variant["crash"], (std::vector<std::string>{"crashed", "crashed"}));
  EXPECT_EQ(by_variant["hang"], (std::vector<std::string>{"timeout", "timeout"}));
  EXPECT_EQ(by_variant["diverge"], (std::vector<std::string>{"diverged", "diverged"}));
  for (const auto& run : store.runs()) {
    if (run.verdict == "crashed") {
      EXPECT_NE(run.message.find("signal 6"), std::string::npos) << run.message;
    }
    if (run.verdict == "timeout") {
      EXPECT_NE(run.message.find("run time limit of 3 s"), std::string::npos) << run.message;
    }
    if (run.verdict == "diverged") {
      ASSERT_TRUE(run.metrics.has_value());
      EXPECT_GT(run.metrics->funnel_violations, 0);
    }
  }
  std::filesystem::remove_all(dir);
}

// --- kill and resume -------------------------------------------------------------------------

std::map<std::string, std::string> results_without_timing(const std::string& db) {
  std::map<std::string, std::string> out;
  campaign::RunStore store(db);
  for (campaign::RunRecord r : store.runs()) {
    r.wall_seconds = 0;
    r.worker = 0;
    std::string key = r.scenario_hash;
    std::string value = r.variant + "|" + r.verdict + "|" + std::to_string(r.seed);
    for (double p : r.point) value += "|" + format_double(p);
    if (r.metrics)
      value += "|" + format_double(r.metrics->max_funnel_ratio) + "|" + format_double(r.metrics->rms_error) + "|" +
               format_double(r.metrics->chattering) + "|" + format_double(r.metrics->golden_deviation) + "|" +
               std::to_string(r.metrics->windows.size());
    out[key] = value;
  }
  return out;
}

TEST(CampaignRunner, KilledPartWayAndStartedAgainItStoresEveryRunExactlyOnceWithTheSameResults) {
  const std::string dir = testing::make_temp_dir("campaign_resume");
  const std::string file =
      write_campaign(dir,
                     "set: {duration: 6.0, components.plant.params.substeps: 5}\n"
                     "variants: {ftc: {}, no_ftc: {components.controller.params.fault_compensation: false}}\n"
                     "axes: {u_k: {path: faults.paper.params.u_k, linear: {from: 0, to: 30, count: 16}}}\n");
  const std::vector<std::string> argv = {SBW_BINARY,      "campaign", file, "--out",
                                         dir + "/killed", "--jobs",   "2",  "--no-report"};
  const pid_t pid = testing::start_process(argv, dir + "/first.log");
  // Kill it once about a third of the 34 runs are stored.
  const std::string db = dir + "/killed/" + campaign::kDatabaseFile;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  std::size_t stored = 0;
  while (std::chrono::steady_clock::now() < until) {
    if (std::filesystem::exists(db)) {
      try {
        stored = campaign::RunStore(db).stored().size();
      } catch (const std::exception&) {
      }
      if (stored >= 10) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_GE(stored, 10u);
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  testing::wait_process(pid, 30);
  const std::size_t before = campaign::RunStore(db).stored().size();
  EXPECT_LT(before, 34u) << "killed part-way";
  // Its workers die with it (PR_SET_PDEATHSIG): gone within a bounded wait, however slow the host.
  const auto gone_by = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!testing::find_processes({"campaign", file}).empty() && std::chrono::steady_clock::now() < gone_by)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_TRUE(testing::find_processes({"campaign", file}).empty());
  // The same command again: it resumes.
  const int status = testing::wait_process(testing::start_process(argv, dir + "/second.log"), 120);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << testing::read_file(dir + "/second.log");
  const std::string second = testing::read_file(dir + "/second.log");
  EXPECT_NE(second.find(std::to_string(before) + " stored before"), std::string::npos) << second;
  // An uninterrupted campaign, for comparison.
  const int clean = testing::wait_process(
      testing::start_process({SBW_BINARY, "campaign", file, "--out", dir + "/clean", "--jobs", "2", "--no-report"},
                             dir + "/clean.log"),
      120);
  ASSERT_TRUE(WIFEXITED(clean) && WEXITSTATUS(clean) == 0);
  const auto resumed = results_without_timing(db);
  const auto reference = results_without_timing(dir + "/clean/" + campaign::kDatabaseFile);
  EXPECT_EQ(resumed.size(), 34u) << "2 goldens + 2 x 16 points, each once";
  EXPECT_EQ(resumed, reference);
  std::filesystem::remove_all(dir);
}

// A campaign over DDS (each run a `sbw launch` of its own) stores what the
// same campaign stores run locally, golden deviation included: the golden
// run's launch writes its trajectory, the others' launches compare with it.
TEST(CampaignRunner, OverDdsItStoresTheResultsOfTheLocalCampaignGoldenDeviationIncluded) {
  const std::string dir = testing::make_temp_dir("campaign_dds");
  auto campaign_file = [&](const std::string& name, const std::string& transport) {
    const std::string path = dir + "/" + name + ".yaml";
    std::ofstream(path) << "base: " << testing::repo_deployment_path("paper-hil.yaml") << "\n"
                        << "set: {duration: 6.0, components.plant.params.substeps: 5, dds.implementation: cyclonedds}\n"
                           "axes: {u_k: {path: faults.paper.params.u_k, values: [5, 60]}}\n"
                           "transport: "
                        << transport << "\ndds: {max_parallel: 1, first_domain: 19}\n";
    return path;
  };
  for (const char* transport : {"local", "dds"}) {
    const std::string file = campaign_file(transport, transport);
    const int status = testing::wait_process(
        testing::start_process({SBW_BINARY, "campaign", file, "--out", dir + "/" + transport, "--no-report", "--quiet"},
                               dir + "/" + transport + ".log"),
        180);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << testing::read_file(dir + "/" + transport + ".log");
  }
  const auto local = results_without_timing(dir + "/local/" + campaign::kDatabaseFile);
  const auto dds = results_without_timing(dir + "/dds/" + campaign::kDatabaseFile);
  EXPECT_EQ(local.size(), 3u) << "a golden run and two points";
  EXPECT_EQ(dds, local);
  int compared = 0;
  for (const campaign::RunRecord& r : campaign::RunStore(dir + "/dds/" + campaign::kDatabaseFile).runs()) {
    ASSERT_TRUE(r.metrics.has_value()) << r.scenario_hash;
    if (r.golden) continue;
    EXPECT_GT(r.metrics->golden_deviation, 0.0) << "u_k " << r.point.at(0) << ": no golden deviation over DDS";
    ++compared;
  }
  EXPECT_EQ(compared, 2);
  std::filesystem::remove_all(dir);
}

// --- shards and merge ------------------------------------------------------------------------

TEST(CampaignRunner, ThreeShardsMergedEqualTheWholeCampaignAndAShardOfAnotherCampaignIsRefused) {
  const std::string dir = testing::make_temp_dir("campaign_shards");
  const std::string body =
      "set: {duration: 6.0, components.plant.params.substeps: 5}\n"
      "variants: {ftc: {}, no_ftc: {components.controller.params.fault_compensation: false}}\n"
      "axes: {u_k: {path: faults.paper.params.u_k, values: [0, 10, 30]}, eta: {path: faults.paper.params.eta, "
      "values: [0.3, 0.9]}}\n";
  const CampaignSpec c = campaign::load_campaign(write_campaign(dir, body), builtin_components());
  auto run = [&](const std::string& out, int64_t shard, int64_t shards) {
    campaign::CampaignOptions o;
    o.out_dir = out;
    o.jobs = 2;
    o.progress = false;
    o.report = false;
    o.shard = shard;
    o.shards = shards;
    return campaign::run_campaign(c, builtin_components(), o);
  };
  int64_t total = 0;
  std::vector<std::string> shard_dirs;
  for (int64_t s = 0; s < 3; ++s) {
    shard_dirs.push_back(dir + "/shard-" + std::to_string(s));
    total += run(shard_dirs.back(), s, 3).ran;
  }
  EXPECT_EQ(total, 14) << "2 goldens + 2 x 6 points, each in one shard";
  EXPECT_EQ(campaign::merge_shards(dir + "/merged", shard_dirs), 14);
  EXPECT_EQ(campaign::merge_shards(dir + "/merged", shard_dirs), 0) << "merging again adds nothing";
  run(dir + "/whole", 0, 1);
  const auto merged = results_without_timing(dir + "/merged/" + campaign::kDatabaseFile);
  EXPECT_EQ(merged.size(), 14u);
  EXPECT_EQ(merged, results_without_timing(dir + "/whole/" + campaign::kDatabaseFile))
      << "the goldens of other shards are run for their trajectories: the deviations agree";
  campaign::RunStore store(dir + "/merged/" + campaign::kDatabaseFile);
  for (const auto& r : store.runs())
    if (!r.golden) {
      EXPECT_FALSE(r.shard.empty()) << "each run says which shard ran it";
    }

  const std::string other_dir = testing::make_temp_dir("campaign_other");
  const CampaignSpec other =
      campaign::load_campaign(write_campaign(other_dir, body + "repeat: 2\n"), builtin_components());
  campaign::CampaignOptions o;
  o.out_dir = other_dir + "/out";
  o.progress = false;
  o.report = false;
  o.jobs = 2;
  campaign::run_campaign(other, builtin_components(), o);
  try {
    campaign::merge_shards(dir + "/merged", {other_dir + "/out"});
    ADD_FAILURE() << "merged a shard of another campaign";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("is a shard of another campaign"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(other_dir);
}

}  // namespace
}  // namespace sbw
