// The paper's section 5 scenario in one process, judged from the files the
// run writes (recording.csv, summary.json), not from internal flags.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "test_support/deployments.h"

namespace sbw {
namespace {

using testing::FinishedRun;
using testing::run_to_files;

TEST(PaperScenario, WorkingVariantStaysInsideThePrescribedFunnelAtEveryStep) {
  FinishedRun r = run_to_files("paper.yaml", "paper");
  const testing::Recording& rec = r.recording;
  ASSERT_EQ(rec.rows.size(), 30000u) << "one row per 1 ms control step over 30 s";
  const std::size_t t = rec.column("t"), chi = rec.column("chi_1"), mu = rec.column("mu"), y = rec.column("y"),
                    y_d = rec.column("y_d"), eta = rec.column("eta"), u_k = rec.column("u_k");
  double worst = 0, worst_after_1s = 0;
  for (const auto& row : rec.rows) {
    // chi_1 as recorded must be y - y_d, and inside (-mu, mu) (rho_min = rho_max = 1).
    ASSERT_DOUBLE_EQ(row[chi], row[y] - row[y_d]);
    ASSERT_LT(std::fabs(row[chi]), row[mu]) << "funnel left at t = " << row[t];
    worst = std::max(worst, std::fabs(row[chi]) / row[mu]);
    if (row[t] >= 1.0) worst_after_1s = std::max(worst_after_1s, std::fabs(row[chi]) / row[mu]);
  }
  // The faults really were there: eta = 0.8, u_k = 5 on [5,10), [15,20), [25,30).
  auto at = [&](double time) { return rec.row(static_cast<std::size_t>(std::llround(time * 1000))); };
  EXPECT_EQ(at(4.999)[eta], 1.0);
  EXPECT_EQ(at(5.0)[eta], 0.8);
  EXPECT_EQ(at(9.999)[u_k], 5.0);
  EXPECT_EQ(at(10.0)[u_k], 0.0);
  EXPECT_EQ(at(25.0)[eta], 0.8);
  // Figures quoted in docs/deviations.md, within a stated tolerance.
  EXPECT_NEAR(worst, 0.727, 0.01);
  EXPECT_LT(worst_after_1s, 0.75);
  EXPECT_EQ(r.summary["outcome"], "completed");
  EXPECT_EQ(r.summary["funnel_violations"]["count"], 0);
  EXPECT_DOUBLE_EQ(r.summary["max_funnel_ratio"].get<double>(), worst);
  EXPECT_LT(r.summary["tracking_error"]["max_abs_after_settle"].get<double>(), 0.005);
  EXPECT_NEAR(r.summary["peak_abs_u_m"].get<double>(), 106.6, 1.0) << "the first step, from the DSC initialisation";
  std::filesystem::remove_all(r.dir);
}

TEST(PaperScenario, PublishedDesignDivergesAndIsReportedCleanly) {
  FinishedRun r = run_to_files("paper-as-published.yaml", "published");
  EXPECT_EQ(r.report.outcome.code, RunOutcome::Code::kDiverged);
  EXPECT_EQ(r.summary["outcome"], "diverged");
  EXPECT_EQ(r.summary["diverged"], true);
  EXPECT_EQ(r.summary["stopped_by"], "plant");
  EXPECT_LE(r.summary["steps_completed"].get<int64_t>(), 5) << "documented: it leaves at once";
  // The documented first command of the design as printed.
  ASSERT_GE(r.recording.rows.size(), 1u);
  EXPECT_NEAR(r.recording.row(0)[r.recording.column("u_m")], -5.39e5, 0.01e5);
  // Everything written is finite and readable.
  for (const auto& row : r.recording.rows)
    for (double v : row) EXPECT_TRUE(std::isfinite(v));
  const std::string text = testing::read_file(r.dir + "/recording.csv");
  EXPECT_EQ(text.find("nan"), std::string::npos);
  EXPECT_EQ(text.find("inf"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(r.dir + "/deployment.resolved.yaml"));
  std::filesystem::remove_all(r.dir);
}

TEST(PaperScenario, WithoutFaultCompensationTheErrorDuringFaultsIsLarger) {
  FinishedRun with = run_to_files("paper.yaml", "ftc", {set_duration(30.0)});
  FinishedRun without = run_to_files("paper-no-ftc.yaml", "noftc");
  EXPECT_EQ(without.summary["outcome"], "completed");
  // Max |delta_f - y_d| over the fault windows after the first one.
  auto max_error_in_faults = [](const testing::Recording& rec) {
    const std::size_t t = rec.column("t"), d = rec.column("delta_f"), yd = rec.column("y_d"), eta = rec.column("eta");
    double m = 0;
    for (const auto& row : rec.rows)
      if (row[t] >= 10.0 && row[eta] < 1.0) m = std::max(m, std::fabs(row[d] - row[yd]));
    return m;
  };
  const double e_ftc = max_error_in_faults(with.recording);
  const double e_no = max_error_in_faults(without.recording);
  EXPECT_LT(e_ftc, e_no) << "fault compensation should help during faults";
  // Documented figures (docs/deviations.md): both stay in the funnel at this fault size.
  EXPECT_EQ(without.summary["funnel_violations"]["count"], 0);
  EXPECT_NEAR(e_ftc, 3.9e-3, 0.5e-3);
  EXPECT_NEAR(e_no, 5.5e-3, 0.5e-3);
  std::filesystem::remove_all(with.dir);
  std::filesystem::remove_all(without.dir);
}

// docs/deviations.md: the (4+tau)/2 psi z_1 term of (33) with its published
// weight destabilises the 1 kHz loop once the funnel narrows.
TEST(PaperScenario, PublishedPsiTermWeightLeavesTheFunnel) {
  const Deployment d = testing::load_repo_deployment("paper.yaml", {{"components.controller.params.k_psi", "2.5"}});
  const std::string dir = testing::make_temp_dir("kpsi");
  const RunReport r = run_deployment(d, builtin_components(), RunOptions{dir, {}});
  EXPECT_EQ(r.outcome.code, RunOutcome::Code::kDiverged);
  EXPECT_GT(r.metrics().funnel_violations, 0);
  EXPECT_NEAR(r.metrics().first_violation_time, 5.884, 0.05);
  std::filesystem::remove_all(dir);
}

// Campaigns integrate the plant with 5 RK4 substeps per 1 ms step instead of
// 10 (deployment/campaigns/fault-tolerance.yaml): the closed loop with 5 and
// with 10 stays within microradians of a 100-substep reference
// (docs/campaigns.md) and reaches the same verdict.
TEST(PaperScenario, FiveSubstepsStayWithinMicroradiansOfTheReference) {
  FinishedRun reference = run_to_files("paper.yaml", "substeps_100", {{"components.plant.params.substeps", "100"}});
  const std::vector<double> exact = reference.recording.values("delta_f");
  for (int substeps : {5, 10}) {
    FinishedRun r =
        run_to_files("paper.yaml", "substeps", {{"components.plant.params.substeps", std::to_string(substeps)}});
    const std::vector<double> delta_f = r.recording.values("delta_f");
    ASSERT_EQ(delta_f.size(), exact.size());
    double worst = 0;
    for (std::size_t i = 0; i < exact.size(); ++i) worst = std::max(worst, std::fabs(delta_f[i] - exact[i]));
    EXPECT_LT(worst, 1e-5) << substeps << " substeps: max |delta_f - reference| [rad]";
    EXPECT_GT(worst, 0.0) << "the substeps setting reached the plant";
    EXPECT_EQ(r.summary["verdict"], reference.summary["verdict"]);
    EXPECT_NEAR(r.summary["max_funnel_ratio"].get<double>(), reference.summary["max_funnel_ratio"].get<double>(), 1e-3);
    std::filesystem::remove_all(r.dir);
  }
  std::filesystem::remove_all(reference.dir);
}

TEST(Determinism, TwoRunsOfTheSameDeploymentAreByteIdentical) {
  FinishedRun a = run_to_files("paper.yaml", "det_a", {set_duration(5.0)});
  FinishedRun b = run_to_files("paper.yaml", "det_b", {set_duration(5.0)});
  const std::string ra = testing::read_file(a.dir + "/recording.csv");
  EXPECT_EQ(ra.size(), testing::read_file(b.dir + "/recording.csv").size());
  EXPECT_TRUE(ra == testing::read_file(b.dir + "/recording.csv"));
  EXPECT_EQ(testing::read_file(a.dir + "/deployment.resolved.yaml"),
            testing::read_file(b.dir + "/deployment.resolved.yaml"));
  std::filesystem::remove_all(a.dir);
  std::filesystem::remove_all(b.dir);
}

TEST(Determinism, TheResolvedDeploymentRepeatsTheRunExactly) {
  FinishedRun a = run_to_files("paper.yaml", "resolved_a", {set_duration(2.0)});
  const Deployment again = load_deployment(a.dir + "/deployment.resolved.yaml", builtin_components());
  const std::string dir = testing::make_temp_dir("resolved_b");
  run_deployment(again, builtin_components(), RunOptions{dir, {}});
  EXPECT_TRUE(testing::read_file(a.dir + "/recording.csv") == testing::read_file(dir + "/recording.csv"));
  EXPECT_EQ(testing::read_file(a.dir + "/deployment.resolved.yaml"),
            testing::read_file(dir + "/deployment.resolved.yaml"))
      << "resolving is idempotent";
  std::filesystem::remove_all(a.dir);
  std::filesystem::remove_all(dir);
}

TEST(Determinism, TheSeedDrivesSensorNoiseReproducibly) {
  auto noisy = [](int64_t seed) {
    Deployment d = testing::load_repo_deployment(
        "paper.yaml", {{"components.sensor.params.noise_std", "0.001"}, set_seed(seed), set_duration(0.5)});
    const std::string dir = testing::make_temp_dir("noise");
    run_deployment(d, builtin_components(), RunOptions{dir, {}});
    std::string text = testing::read_file(dir + "/recording.csv");
    std::filesystem::remove_all(dir);
    return text;
  };
  EXPECT_TRUE(noisy(7) == noisy(7));
  EXPECT_FALSE(noisy(7) == noisy(8));
}

// Times in summary.json are the whole nanoseconds of their step: the
// second fault window starts at 15, not at 15000 * 1e-9 * 1e6 =
// 15.000000000000002 (what a reader comparing with the schedule would trip on).
TEST(Reports, TimesInTheSummaryAreTheWholeNanosecondsOfTheirStep) {
  FinishedRun r = run_to_files("paper.yaml", "times");
  const std::string text = testing::read_file(r.dir + "/summary.json");
  EXPECT_NE(text.find("\"simulated_seconds\": 30.0,"), std::string::npos) << text;
  EXPECT_NE(text.find("\"metric_last_time\": 29.999,"), std::string::npos) << text;
  const auto& windows = r.summary["fault_windows"]["windows"];
  ASSERT_EQ(windows.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(windows[i]["start"].get<double>(), 5.0 + 10.0 * i) << windows[i].dump();
    EXPECT_EQ(windows[i]["end"].get<double>(), 10.0 + 10.0 * i) << windows[i].dump();
  }
  std::filesystem::remove_all(r.dir);
}

TEST(CommandLine, RunPrintsTheSummaryAndWritesTheFiles) {
  const std::string dir = testing::make_temp_dir("cli_run");
  const std::string cmd = std::string(SBW_BINARY) + " run " + testing::repo_deployment_path("paper.yaml") + " --out " +
                          dir + "/out --duration 1 --quiet > " + dir + "/stdout.txt";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  const std::string out = testing::read_file(dir + "/stdout.txt");
  EXPECT_NE(out.find("paper: completed after 1000 of 1000 steps"), std::string::npos) << out;
  EXPECT_NE(out.find("funnel: max |chi_1|/mu"), std::string::npos) << out;
  for (const char* f : {"recording.csv", "summary.json", "deployment.resolved.yaml"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/out/" + f)) << f;
  const std::string diverged = std::string(SBW_BINARY) + " run " +
                               testing::repo_deployment_path("paper-as-published.yaml") + " --out " + dir +
                               "/pub --quiet > /dev/null";
  EXPECT_EQ(WEXITSTATUS(std::system(diverged.c_str())), 3) << "exit code 3: diverged";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sbw
