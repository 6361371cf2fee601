// sbw: run, validate (and later launch) steer-by-wire deployments.
//
//   sbw run DEPLOYMENT --out DIR [--seed N] [--duration S] [--quiet]
//   sbw validate DEPLOYMENT
//   sbw components
//
// Exit codes: 0 run completed, 1 unexpected error, 2 configuration error,
// 3 run diverged (results written), 4 run failed (results written).

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "app/run.h"
#include "runtime/deployment.h"
#include "runtime/registry.h"

namespace {

constexpr int kExitError = 1;
constexpr int kExitConfig = 2;
constexpr int kExitDiverged = 3;
constexpr int kExitFailed = 4;

struct RunArgs {
  std::string deployment;
  std::string out_dir;
  int64_t seed = 0;
  double duration = 0;
  bool quiet = false;
};

sbw::DeploymentOverrides overrides_from(const CLI::App& cmd, const RunArgs& a) {
  sbw::DeploymentOverrides o;
  if (cmd.count("--seed") > 0) o.has_seed = true, o.seed = a.seed;
  if (cmd.count("--duration") > 0) o.has_duration = true, o.duration = a.duration;
  return o;
}

int cmd_run(const CLI::App& cmd, const RunArgs& a) {
  const sbw::Deployment d = sbw::load_deployment(a.deployment, sbw::builtin_components(), overrides_from(cmd, a));
  sbw::RunOptions options;
  options.out_dir = a.out_dir;
  if (!a.quiet)
    options.progress = [](int64_t done, int64_t total) {
      spdlog::info("step {}/{} ({:.0f} %)", done, total, 100.0 * static_cast<double>(done) / static_cast<double>(total));
    };
  if (!a.quiet) spdlog::info("running '{}' ({} steps of {} ns) into {}", d.name, d.steps, d.period_ns, a.out_dir);
  const sbw::RunReport r = sbw::run_deployment(d, sbw::builtin_components(), options);
  fmt::print("{}", sbw::summary_text(d, r));
  fmt::print("  results: {}/recording.csv, {}/{}, {}/{}\n", a.out_dir, a.out_dir, sbw::kSummaryFile, a.out_dir,
             sbw::kResolvedDeploymentFile);
  switch (r.outcome.code) {
    case sbw::RunOutcome::Code::kCompleted: return 0;
    case sbw::RunOutcome::Code::kDiverged: return kExitDiverged;
    case sbw::RunOutcome::Code::kFailed: break;
  }
  return kExitFailed;
}

int cmd_validate(const std::string& path) {
  const sbw::Deployment d = sbw::load_deployment(path, sbw::builtin_components());
  // Building and wiring the components checks ports, types and same-step cycles too.
  const std::vector<std::string> order = sbw::check_wiring(d, sbw::builtin_components());
  fmt::print("{}: ok: '{}', {} components, {} steps of {} ns, hash {:016x}\n  execution order: {}\n", path, d.name,
             order.size(), d.steps, d.period_ns, d.hash, fmt::join(order, " -> "));
  return 0;
}

int cmd_components() {
  const auto& reg = sbw::builtin_components();
  for (const std::string& n : reg.names()) fmt::print("{:16} {}\n", n, reg.find(n)->summary);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sbw: deterministic steer-by-wire component system (see README.md)"};
  app.require_subcommand(1);

  RunArgs run_args;
  CLI::App* run = app.add_subcommand("run", "Run a deployment in one process and write its results");
  run->add_option("deployment", run_args.deployment, "Deployment YAML file")->required();
  run->add_option("--out,-o", run_args.out_dir, "Output directory (created if missing)")->required();
  run->add_option("--seed", run_args.seed, "Override the deployment's seed")->check(CLI::NonNegativeNumber);
  run->add_option("--duration", run_args.duration, "Override the simulated duration [s]")
      ->check(CLI::PositiveNumber);
  run->add_flag("--quiet,-q", run_args.quiet, "No progress output");

  std::string validate_path;
  CLI::App* validate = app.add_subcommand("validate", "Check a deployment file (keys, values, wiring) without running");
  validate->add_option("deployment", validate_path, "Deployment YAML file")->required();

  CLI::App* components = app.add_subcommand("components", "List the component types a deployment can use");

  CLI11_PARSE(app, argc, argv);
  try {
    if (*run) return cmd_run(*run, run_args);
    if (*validate) return cmd_validate(validate_path);
    if (*components) return cmd_components();
  } catch (const sbw::ConfigError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return kExitConfig;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return kExitError;
  }
  return kExitError;
}
