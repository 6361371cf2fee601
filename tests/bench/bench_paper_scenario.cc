// Benchmarks of the one-process loop (Google Benchmark).
//
//   BM_PaperScenario/files:0  the 30 s paper scenario, no files (simulation only)
//   BM_PaperScenario/files:1  the same, writing recording.csv, summary.json, resolved deployment
//   BM_<Component>Step        the cost of one step of each component, inputs fixed
//
// Run: build/bench_paper_scenario  (see README.md "Performance").

#include <benchmark/benchmark.h>

#include <filesystem>

#include "app/run.h"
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
    benchmark::DoNotOptimize(r.stats.max_funnel_ratio);
  }
  state.counters["sim_s_per_wall_s"] =
      benchmark::Counter(d.duration * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  if (files) std::filesystem::remove_all(out);
}
BENCHMARK(BM_PaperScenario)->ArgName("files")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// One step of each component of the paper deployment, inputs as wired in a
// real run: the executor is driven step by step and each component is timed
// by repeating its step on the same inputs.
void BM_ComponentStep(benchmark::State& state, const std::string& component) {
  const sbw::Deployment d = sbw::testing::load_repo_deployment("paper.yaml");
  sbw::testing::SteppedLoop loop(d, 1000);  // run 1 s so inputs are realistic
  sbw::Component& c = loop.component(component);
  sbw::StepContext ctx = loop.context();
  for (auto _ : state) {
    sbw::StepStatus s = c.step(ctx);
    benchmark::DoNotOptimize(s.code);
  }
}
BENCHMARK_CAPTURE(BM_ComponentStep, reference, std::string("reference"));
BENCHMARK_CAPTURE(BM_ComponentStep, plant_10_substeps, std::string("plant"));
BENCHMARK_CAPTURE(BM_ComponentStep, sensor, std::string("sensor"));
BENCHMARK_CAPTURE(BM_ComponentStep, observer, std::string("observer"));
BENCHMARK_CAPTURE(BM_ComponentStep, controller, std::string("controller"));
BENCHMARK_CAPTURE(BM_ComponentStep, fault_injector, std::string("fault_injector"));
BENCHMARK_CAPTURE(BM_ComponentStep, recorder_no_file, std::string("recorder"));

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
