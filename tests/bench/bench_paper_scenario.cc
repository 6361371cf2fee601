// Benchmarks of the one-process loop (Google Benchmark).
//
//   BM_PaperScenario/files:0  the 30 s paper scenario, no files (simulation only)
//   BM_PaperScenario/files:1  the same, writing recording.csv, summary.json, resolved deployment
//   BM_ComponentStep/<name>   the cost of one step of each component, inputs fixed
//   BM_FaultCost/faults:F     the same scenario, no files, with F = 1: five faults configured
//                             (scripts/bench_faults.py: interleaved, the ratio)
//   BM_Table2/dsc:D/horizon:H the paper scenario for H = 30, 50, 100 s of simulated time, no files,
//                             with the DSC controller (D = 0, paper.yaml) or with exact derivatives
//                             (D = 1, paper-no-dsc.yaml): the paper's Table 2. scripts/table2.py runs
//                             these interleaved and writes docs/reproduction/table2.md.
//
// Run: build/bench_paper_scenario  (docs/benchmarks/performance.md).

#include <benchmark/benchmark.h>

#include <filesystem>

#include "run/run.h"
#include "control_math/fuzzy_basis.h"
#include "plant/vehicle_model.h"
#include "test_support/deployments.h"

namespace {

void BM_PaperScenario(benchmark::State& state) {
  const bool files = state.range(0) != 0;
  const sbw::Deployment d = sbw::testing::load_repo_deployment("paper.yaml");
  const std::string out = files ? (std::filesystem::temp_directory_path() / "sbw_bench_paper").string() : "";
  for (auto _ : state) {
    sbw::RunReport r = sbw::run_deployment(d, sbw::builtin_components(), sbw::RunOptions{out, {}});
    if (!r.outcome.completed()) state.SkipWithError("paper scenario did not complete");
    benchmark::DoNotOptimize(r.metrics().max_funnel_ratio);
  }
  state.counters["sim_s_per_wall_s"] =
      benchmark::Counter(d.duration * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  if (files) std::filesystem::remove_all(out);
}
BENCHMARK(BM_PaperScenario)->ArgName("files")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The cost of fault application: the 30 s paper scenario, no files, with and
// without five faults of four categories configured, each active half of
// the time (scripts/bench_faults.py runs them interleaved and reports the ratio).
void BM_FaultCost(benchmark::State& state) {
  sbw::Overrides o;
  if (state.range(0) != 0)
    o = {{"faults.bias",
          "{kind: sensor.bias, target: measurement.y, schedule: {periodic: {period: 2, duty: 0.5, phase: 0}}, "
          "params: {bias: 0.001}}"},
         {"faults.noise",
          "{kind: sensor.noise, target: measurement.y, schedule: {periodic: {period: 3, duty: 0.5, phase: 1}}, "
          "params: {std: 0.0002}}"},
         {"faults.late",
          "{kind: communication.delay, target: estimate, schedule: {periodic: {period: 4, duty: 0.5, phase: 0}}, "
          "params: {steps: 1}}"},
         {"faults.drift",
          "{kind: actuator.drift, target: actuation, schedule: {periodic: {period: 6, duty: 0.5, phase: 2}}, "
          "params: {rate: 0.5}}"},
         {"faults.road",
          "{kind: environment.cornering_stiffness, target: plant, "
          "schedule: {periodic: {period: 10, duty: 0.5, phase: 3}}, params: {factor: 0.7}}"}};
  const sbw::Deployment d = sbw::testing::load_repo_deployment("paper.yaml", o);
  for (auto _ : state) {
    sbw::RunReport r = sbw::run_deployment(d, sbw::builtin_components(), sbw::RunOptions{"", {}, nullptr});
    if (!r.outcome.completed()) state.SkipWithError("the run did not complete");
    benchmark::DoNotOptimize(r.results.metrics);
  }
}
BENCHMARK(BM_FaultCost)->ArgName("faults")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(1.0);

// Table 2: execution time of the whole one-process loop, DSC against exact derivatives.
void BM_Table2(benchmark::State& state) {
  const bool exact = state.range(0) == 0;  // dsc:0 = without DSC
  const sbw::Deployment d = sbw::testing::load_repo_deployment(
      exact ? "paper-no-dsc.yaml" : "paper.yaml", {sbw::set_duration(static_cast<double>(state.range(1)))});
  for (auto _ : state) {
    sbw::RunReport r = sbw::run_deployment(d, sbw::builtin_components(), sbw::RunOptions{"", {}});
    if (!r.outcome.completed()) state.SkipWithError("the run did not complete");
    benchmark::DoNotOptimize(r.metrics().max_funnel_ratio);
  }
}
BENCHMARK(BM_Table2)->ArgNames({"dsc", "horizon"})->ArgsProduct({{1, 0}, {30, 50, 100}})->Unit(benchmark::kMillisecond);

// One step of each component of a deployment, inputs as wired in a real run:
// the executor is driven step by step and each component is timed by
// repeating its step on the same inputs.
void BM_ComponentStep(benchmark::State& state, const std::string& deployment, const std::string& component) {
  const sbw::Deployment d = sbw::testing::load_repo_deployment(deployment);
  sbw::testing::SteppedLoop loop(d, 1000);  // run 1 s so inputs are realistic
  sbw::Component& c = loop.component(component);
  sbw::StepContext ctx = loop.context();
  for (auto _ : state) {
    sbw::StepStatus s = c.step(ctx);
    benchmark::DoNotOptimize(s.code);
  }
}
BENCHMARK_CAPTURE(BM_ComponentStep, reference, std::string("paper.yaml"), std::string("reference"));
BENCHMARK_CAPTURE(BM_ComponentStep, plant_10_substeps, std::string("paper.yaml"), std::string("plant"));
BENCHMARK_CAPTURE(BM_ComponentStep, sensor, std::string("paper.yaml"), std::string("sensor"));
BENCHMARK_CAPTURE(BM_ComponentStep, observer, std::string("paper.yaml"), std::string("observer"));
BENCHMARK_CAPTURE(BM_ComponentStep, controller, std::string("paper.yaml"), std::string("controller"));
BENCHMARK_CAPTURE(BM_ComponentStep, controller_without_dsc, std::string("paper-no-dsc.yaml"),
                  std::string("controller"));
BENCHMARK_CAPTURE(BM_ComponentStep, fault_injector, std::string("paper.yaml"), std::string("fault_injector"));
BENCHMARK_CAPTURE(BM_ComponentStep, recorder_no_file, std::string("paper.yaml"), std::string("recorder"));

void BM_VehicleDerivative(benchmark::State& state) {
  const sbw::plant::Coefficients k{sbw::plant::VehicleParams{}};
  sbw::plant::State x{0.1, 0.01, 0.05, 0.2};
  for (auto _ : state) {
    benchmark::DoNotOptimize(x);
    auto dx = sbw::plant::derivative(k, x, 10.0, 1.0);
    benchmark::DoNotOptimize(dx);
  }
}
BENCHMARK(BM_VehicleDerivative);

void BM_FuzzyBasis4(benchmark::State& state) {
  double x[4] = {0.1, 0.2, -0.3, 1.5};
  for (auto _ : state) {
    benchmark::DoNotOptimize(x);
    auto phi = sbw::control::fuzzy_basis(x, 4);
    benchmark::DoNotOptimize(phi);
  }
}
BENCHMARK(BM_FuzzyBasis4);

}  // namespace

BENCHMARK_MAIN();
