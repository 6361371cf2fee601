// sbw: run, launch and validate steer-by-wire deployments.
//
//   sbw run DEPLOYMENT --out DIR [--seed N] [--duration S] [--set PATH=VALUE ...] [--quiet]
//   sbw launch DEPLOYMENT --out DIR [--host NAME] [--domain-id N] [--seed N] [--duration S] [--set ...]
//              [--wakeup-probe]
//   sbw component NAME --deployment F --out DIR [--domain-id N] [--set ...] [--quiet]
//   sbw process NAME --deployment F --out DIR [--domain-id N] [--set ...] [--quiet]
//   sbw validate DEPLOYMENT [--set ...]
//   sbw security init DEPLOYMENT [--set ...] [--force] [--days N]
//   sbw components
//
// Exit codes (run/exit_codes.h): 0 completed inside the funnel, 1 unexpected
// error, 2 configuration error, 3 run diverged, 4 run failed, 5 completed but
// the tracking error left the funnel (results written for 3, 4 and 5).

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <climits>
#include <filesystem>

#include "builtin/builtin.h"
#include "launch/component_process.h"
#include "launch/crash_report.h"
#include "campaign/campaign_file.h"
#include "campaign/campaign_runner.h"
#include "run/exit_codes.h"
#include "launch/launcher.h"
#include "launch/replay.h"
#include "recorder/live_server.h"
#include "recording/mcap_recovery.h"
#include "run/run.h"
#include "launch/security_init.h"
#include "runtime/atomic_file.h"
#include "deployment/deployment.h"
#include "runtime/registry.h"

namespace {

using sbw::kExitConfig;
using sbw::kExitError;

std::atomic<bool> g_stop{false};

extern "C" void on_stop_signal(int) { g_stop.store(true); }

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

struct RunArgs {
  std::string deployment;
  std::string out_dir;
  std::string component;
  std::string host;
  // As typed: the deployment's own checks judge them (ranges, finiteness),
  // and errors name the option.
  std::string seed, duration, domain_id;
  std::vector<std::string> sets;  // --set path=value, in order
  bool quiet = false;
  bool is_process = false;
  uint64_t run_nonce = 0;  // launch/process/component: mixed into the run id (0: none / random per launch)
  std::string live;        // --live [ADDRESS:]PORT: the recorder serves a Foxglove live view
  std::string golden, save_trajectory;  // the metrics component's trajectory files (campaigns)
  bool wakeup_probe = false;            // launch: the machine's wake-ups beside a real-time run
};

// --golden and --save-trajectory on run, launch, component and process: the
// run_metrics component's delta_f trajectory, as campaigns use it (not part
// of the deployment: they change what is measured, not what runs).
void add_trajectory_options(CLI::App& cmd, RunArgs& a) {
  cmd.add_option("--golden", a.golden,
                 "A trajectory written by --save-trajectory: summary.json's golden_deviation is the max "
                 "|delta_f - its delta_f| over the run")
      ->check(CLI::ExistingFile);
  cmd.add_option("--save-trajectory", a.save_trajectory,
                 "Write the run's delta_f, one double per step (the metrics component's), for --golden");
}

// The component files (BuildContext::files) these options give.
std::map<std::string, std::string> component_files(const RunArgs& a) {
  std::map<std::string, std::string> files;
  if (!a.live.empty()) files["live"] = a.live;
  if (!a.golden.empty()) files["golden"] = a.golden;
  if (!a.save_trajectory.empty()) files["save_trajectory"] = a.save_trajectory;
  return files;
}

// --live on run, launch, component and process (not part of the deployment:
// watching a run does not change it, nor its hashes).
void add_live_option(CLI::App& cmd, RunArgs& a) {
  cmd.add_option("--live", a.live,
                 "Serve a live view for Foxglove (WebSocket, ws://ADDRESS:PORT) from the recorder; "
                 "[ADDRESS:]PORT, address 127.0.0.1 unless given")
      ->check(CLI::Validator(
          [](std::string& text) {
            try {
              std::string address;
              uint16_t port = 0;
              sbw::parse_live_endpoint(text, address, port);
              return std::string();
            } catch (const std::exception& e) {
              return std::string(e.what());
            }
          },
          "[ADDRESS:]PORT"));
}

// --seed, --duration and --domain-id are shorthands for --set; the --set
// assignments follow them, in the order given (a later one wins).
sbw::Overrides overrides_from(const CLI::App& cmd, const RunArgs& a) {
  sbw::Overrides o;
  auto given = [&cmd](const char* name) {
    const CLI::Option* opt = cmd.get_option_no_throw(name);
    return opt != nullptr && opt->count() > 0;
  };
  if (given("--seed")) o.emplace_back("seed", a.seed, "--seed " + a.seed);
  if (given("--duration")) o.emplace_back("duration", a.duration, "--duration " + a.duration);
  if (given("--domain-id")) o.emplace_back("dds.domain_id", a.domain_id, "--domain-id " + a.domain_id);
  for (const std::string& s : a.sets) o.push_back(sbw::Override::parse(s));
  return o;
}

void add_set_option(CLI::App& cmd, RunArgs& a) {
  cmd.add_option("--set", a.sets,
                 "Override one value of the deployment: --set dotted.path=value (repeatable; YAML value), e.g. "
                 "--set components.plant.params.substeps=20")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

std::string self_executable() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw std::runtime_error("cannot find the sbw executable (/proc/self/exe)");
  return std::string(buf, static_cast<std::size_t>(n));
}

void print_result_files(const std::string& out_dir, const sbw::RunReport& r) {
  std::string files;
  if (r.results.recording && !r.results.recording->path.empty()) files = r.results.recording->path + ", ";
  fmt::print("  results: {}{}/{}, {}/{}\n", files, out_dir, sbw::kSummaryFile, out_dir, sbw::kResolvedDeploymentFile);
}

int64_t total_deadline_misses(const sbw::RunReport& r) {
  int64_t misses = 0;
  for (const auto& [component, t] : r.timing) misses += t.deadline_misses;
  return misses;
}

int cmd_launch(const CLI::App& cmd, const RunArgs& a) {
  const sbw::Deployment d = sbw::load_deployment(a.deployment, sbw::builtin_components(), overrides_from(cmd, a));
  install_stop_handlers();
  if (!a.quiet)
    spdlog::info("launching '{}' ({} components, DDS domain {}) into {}", d.name, d.components.size(),
                 d.dds.domain_id, a.out_dir);
  const sbw::LaunchReport r = sbw::launch_deployment(d, sbw::builtin_components(), sbw::builtin_transports(),
                                                     {a.out_dir, a.host, self_executable(), &g_stop, a.run_nonce, a.live,
                                                      !a.quiet, a.golden, a.save_trajectory, a.wakeup_probe});
  fmt::print("{}", sbw::summary_text(d, r.run));
  fmt::print("  launch to step 0: {:.3f} s\n", r.launch_to_step0_seconds);
  fmt::print("{}", sbw::host_figures_text(r.host, total_deadline_misses(r.run)));
  print_result_files(a.out_dir, r.run);
  return r.exit_code;
}

int cmd_component(const CLI::App& cmd, const RunArgs& a) {
  const sbw::Deployment d = sbw::load_deployment(a.deployment, sbw::builtin_components(), overrides_from(cmd, a));
  install_stop_handlers();
  return sbw::run_component_process(d, sbw::builtin_components(), sbw::builtin_transports(),
                                    {a.component, a.is_process, a.out_dir, !a.quiet, &g_stop, a.run_nonce,
                                     component_files(a)});
}

// --out: a directory that can be made or already is one.
CLI::Validator usable_output_directory() {
  return CLI::Validator(
      [](std::string& dir) -> std::string {
        if (dir.empty()) return "must name a directory, got an empty string";
        std::error_code ec;
        if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
          return "'" + dir + "' exists and is not a directory";
        return "";
      },
      "DIR");
}

// --seed, --duration, --domain-id, --quiet: the same on every subcommand that runs.
void add_run_overrides(CLI::App& cmd, RunArgs& a) {
  cmd.add_option("--seed", a.seed, "Override the deployment's seed (an integer in [0, 2^63-1])");
  cmd.add_option("--duration", a.duration, "Override the simulated duration [s] (> 0, at most 10^8 steps)");
  cmd.add_option("--domain-id", a.domain_id, "Override dds.domain_id, 0-232 (kept in the resolved deployment)");
  cmd.add_flag("--quiet,-q", a.quiet, "No progress output");
  add_set_option(cmd, a);
}

void add_process_options(CLI::App& cmd, RunArgs& a) {
  cmd.add_option("--deployment,-d", a.deployment, "Deployment YAML file (transport: dds)")->required();
  cmd.add_option("--run-nonce", a.run_nonce,
                 "Mixed into the run id of every sample (the launcher passes its own); processes of one run on "
                 "several hosts need the same");
  cmd.add_option("--out,-o", a.out_dir, "Output directory (shared by all processes of the run)")
      ->required()
      ->check(usable_output_directory());
  add_run_overrides(cmd, a);
  add_live_option(cmd, a);
  add_trajectory_options(cmd, a);
}

int cmd_run(const CLI::App& cmd, const RunArgs& a) {
  const sbw::Deployment d = sbw::load_deployment(a.deployment, sbw::builtin_components(), overrides_from(cmd, a));
  install_stop_handlers();
  sbw::RunOptions options;
  options.out_dir = a.out_dir;
  options.stop = &g_stop;
  options.files = component_files(a);
  if (!a.quiet)
    options.progress = [](int64_t done, int64_t total) {
      spdlog::info("step {}/{} ({:.0f} %)", done, total, 100.0 * static_cast<double>(done) / static_cast<double>(total));
    };
  if (!a.quiet) spdlog::info("running '{}' ({} steps of {} ns) into {}", d.name, d.steps, d.period_ns, a.out_dir);
  const sbw::RunReport r = sbw::run_deployment(d, sbw::builtin_components(), options);
  fmt::print("{}", sbw::summary_text(d, r));
  print_result_files(a.out_dir, r);
  return sbw::exit_code_of(r.verdict());
}

int cmd_validate(const CLI::App& cmd, const RunArgs& a) {
  const std::string& path = a.deployment;
  const sbw::Deployment d = sbw::load_deployment(path, sbw::builtin_components(), overrides_from(cmd, a));
  // Building and wiring the components checks ports, types and same-step cycles too.
  const std::vector<std::string> order = sbw::check_wiring(d, sbw::builtin_components());
  fmt::print("{}: ok: '{}', {} components, {} steps of {} ns, deployment hash {:016x}, scenario hash {:016x}\n"
             "  execution order: {}\n",
             path, d.name, order.size(), d.steps, d.period_ns, d.hash, d.scenario_hash, fmt::join(order, " -> "));
  return 0;
}

int cmd_security_init(const CLI::App& cmd, const RunArgs& a, const sbw::SecurityInitOptions& options) {
  const sbw::Deployment d = sbw::load_deployment(a.deployment, sbw::builtin_components(), overrides_from(cmd, a));
  const sbw::SecurityInitResult r = sbw::init_security(d, sbw::builtin_components(), options);
  fmt::print("{}: DDS Security files of '{}' in {}\n  CA: ca.cert.pem (key ca.key.pem); governance-encrypt.p7s, "
             "-sign.p7s, -none.p7s (the deployment uses: {})\n  identities and permissions of {} processes: {}\n",
             a.deployment, d.name, r.directory, d.dds.security.protection, r.processes.size(),
             fmt::join(r.processes, ", "));
  if (!d.dds.security.enabled)
    fmt::print("  note: dds.security.enabled is false in this deployment: its runs do not use these files\n");
  return 0;
}

struct CampaignArgs {
  std::string file;
  std::string out_dir;
  int64_t jobs = 0;
  std::string shard;  // I/N
  bool quiet = false;
  bool no_report = false;
  bool dry_run = false;
  std::string merge_out;
  std::vector<std::string> merge_dirs;
  std::string report_dir;
};

void parse_shard(const std::string& shard, sbw::campaign::CampaignOptions& o) {
  if (shard.empty()) return;
  long long i = -1, n = -1;
  char tail = 0;
  if (std::sscanf(shard.c_str(), "%lld/%lld%c", &i, &n, &tail) != 2 || n < 1 || i < 0 || i >= n)
    throw sbw::ConfigError(fmt::format("--shard {}: must be I/N with 0 <= I < N, e.g. 0/4", shard));
  o.shard = i;
  o.shards = n;
}

int cmd_campaign(const CampaignArgs& a) {
  const sbw::campaign::CampaignSpec c = sbw::campaign::load_campaign(a.file, sbw::builtin_components());
  sbw::campaign::CampaignOptions o;
  parse_shard(a.shard, o);
  if (a.dry_run) {
    const sbw::campaign::CampaignPlan p = sbw::campaign::check_campaign(c, sbw::builtin_components(), o.shard, o.shards);
    std::string variants;
    for (const auto& [v, n] : p.per_variant) variants += fmt::format("{}{} {}", variants.empty() ? "" : ", ", v, n);
    fmt::print("{}: {} runs ({} golden; {} points x {} repeats per variant: {}){}; every deployment is valid\n", c.name,
               p.total, p.golden, p.points, c.repeat, variants,
               o.shards > 1 ? fmt::format("; shard {}: {} runs", a.shard, p.in_shard) : "");
    return 0;
  }
  if (a.out_dir.empty()) throw sbw::ConfigError("sbw campaign FILE --out DIR (or --dry-run)");
  o.out_dir = a.out_dir;
  o.jobs = a.jobs;
  o.progress = !a.quiet;
  o.executable = self_executable();
  o.report = !a.no_report;
  install_stop_handlers();
  o.stop = &g_stop;
  if (!a.quiet)
    spdlog::info("campaign '{}' ({} variants, {} axes{}) into {}", c.name, c.variants.size(), c.axes.size(),
                 a.shard.empty() ? "" : ", shard " + a.shard, a.out_dir);
  const sbw::campaign::CampaignReport r = sbw::campaign::run_campaign(c, sbw::builtin_components(), o);
  std::string verdicts;
  for (const auto& [v, n] : r.verdicts) verdicts += fmt::format("{}{} {}", verdicts.empty() ? "" : ", ", n, v);
  fmt::print("{}: {} runs: {} run now ({}), {} stored before; {:.1f} s{}\n", c.name, r.total, r.ran,
             verdicts.empty() ? "-" : verdicts, r.already_stored, r.wall_seconds,
             r.interrupted ? "; interrupted: the same command resumes" : "");
  fmt::print("  results: {}/{}{}\n", a.out_dir, sbw::campaign::kDatabaseFile,
             o.report && !r.interrupted ? ", " + a.out_dir + "/report.html, " + a.out_dir + "/runs.csv" : "");
  return r.interrupted ? sbw::kExitFailed : 0;
}

int cmd_campaign_merge(const CampaignArgs& a) {
  const int64_t added = sbw::campaign::merge_shards(a.merge_out, a.merge_dirs);
  fmt::print("merged {} shards into {}/{}: {} runs added\n", a.merge_dirs.size(), a.merge_out,
             sbw::campaign::kDatabaseFile, added);
  if (!a.no_report) sbw::campaign::render_report(a.merge_out);
  return 0;
}

int cmd_components() {
  const auto& reg = sbw::builtin_components();
  for (const std::string& n : reg.names()) fmt::print("{:16} {}\n", n, reg.find(n)->summary);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  sbw::install_crash_report();
  CLI::App app{"sbw: deterministic steer-by-wire component system (see README.md)"};
  app.require_subcommand(1);

  RunArgs run_args;
  CLI::App* run = app.add_subcommand("run", "Run a deployment in one process and write its results");
  run->add_option("deployment", run_args.deployment, "Deployment YAML file")->required();
  run->add_option("--out,-o", run_args.out_dir, "Output directory (created if missing)")->required()->check(usable_output_directory());
  add_run_overrides(*run, run_args);
  add_live_option(*run, run_args);
  add_trajectory_options(*run, run_args);

  RunArgs launch_args;
  CLI::App* launch =
      app.add_subcommand("launch", "Run a deployment as one process per component (or process group) over DDS");
  launch->add_option("deployment", launch_args.deployment, "Deployment YAML file (transport: dds)")->required();
  launch->add_option("--out,-o", launch_args.out_dir, "Output directory (created if missing)")
      ->required()
      ->check(usable_output_directory());
  launch->add_option("--host", launch_args.host, "Start only the components placed on this host of the deployment");
  launch->add_option("--run-nonce", launch_args.run_nonce,
                     "Run-id nonce of the children (default: random; with --host: 0, or give every host's launch the "
                     "same)");
  add_run_overrides(*launch, launch_args);
  add_live_option(*launch, launch_args);
  add_trajectory_options(*launch, launch_args);
  launch->add_flag("--wakeup-probe", launch_args.wakeup_probe,
                   "Real time: a launcher thread per CPU measures the machine's own wake-ups at 1 kHz beside the run "
                   "(host_cpu.csv's probe columns, summary.json's wakeup_probe, wakeup_probe.csv); it costs a "
                   "wake-up a millisecond per CPU");

  RunArgs component_args;
  CLI::App* component = app.add_subcommand(
      "component", "Run one component of a deployment (with the others of its process, if grouped), over DDS");
  component->add_option("name", component_args.component, "Component name in the deployment")->required();
  add_process_options(*component, component_args);

  RunArgs process_args;
  process_args.is_process = true;
  CLI::App* process = app.add_subcommand(
      "process", "Run one process of a deployment (the components with that `process:`), over DDS");
  process->add_option("name", process_args.component, "Process name in the deployment")->required();
  add_process_options(*process, process_args);

  RunArgs validate_args;
  CLI::App* validate = app.add_subcommand("validate", "Check a deployment file (keys, values, wiring) without running");
  validate->add_option("deployment", validate_args.deployment, "Deployment YAML file")->required();
  add_set_option(*validate, validate_args);

  CLI::App* components = app.add_subcommand("components", "List the component types a deployment can use");

  RunArgs security_args;
  sbw::SecurityInitOptions security_options;
  CLI::App* security = app.add_subcommand("security", "DDS Security files of a deployment (docs/security.md)");
  security->require_subcommand(1);
  CLI::App* security_init = security->add_subcommand(
      "init", "Make a development CA, one identity per process and the signed governance and permissions "
              "documents (from the deployment's wiring) in dds.security.directory");
  security_init->add_option("deployment", security_args.deployment, "Deployment YAML file")->required();
  add_set_option(*security_init, security_args);
  security_init->add_flag("--force", security_options.force, "Replace existing files (a new CA)");
  security_init->add_option("--days", security_options.valid_days, "Validity of certificates and permissions")
      ->check(CLI::Range(1, 36500));

  CampaignArgs campaign_args;
  CLI::App* campaign = app.add_subcommand(
      "campaign", "Run a fault-injection campaign (docs/campaigns.md): all its runs, stored in DIR/campaign.sqlite; "
                  "killed and started again, it resumes");
  campaign->add_option("file", campaign_args.file, "Campaign YAML file");
  campaign->add_option("--out,-o", campaign_args.out_dir, "Output directory (database, report)")
      ->check(usable_output_directory());
  campaign->add_option("--jobs,-j", campaign_args.jobs, "Worker processes (default: the campaign's, else the cores)")
      ->check(CLI::NonNegativeNumber);
  campaign->add_option("--shard", campaign_args.shard, "Run only shard I of N (I/N), into its own database");
  campaign->add_flag("--quiet,-q", campaign_args.quiet, "No progress output");
  campaign->add_flag("--no-report", campaign_args.no_report, "Do not render report.html at the end");
  campaign->add_flag("--dry-run", campaign_args.dry_run,
                     "Check the file and every run's deployment, print how many runs there are; run nothing");
  CLI::App* merge = campaign->add_subcommand("merge", "Join the databases of shards of one campaign");
  merge->add_option("--out,-o", campaign_args.merge_out, "Output directory")->required();
  merge->add_option("shards", campaign_args.merge_dirs, "Shard output directories")->required();
  merge->add_flag("--no-report", campaign_args.no_report, "Do not render report.html");

  CLI::App* replay = app.add_subcommand(
      "replay", "Run one component of a recorded run (MCAP) again against its recorded inputs; compare its outputs");
  std::string replay_dir, replay_component_name, replay_out;
  std::vector<std::string> replay_sets;
  replay->add_option("run_dir", replay_dir, "Output directory of a run recorded as MCAP")->required()->check(CLI::ExistingDirectory);
  replay->add_option("--component,-c", replay_component_name, "The component to replay")->required();
  replay->add_option("--set", replay_sets, "Override one value of the run's deployment (e.g. a gain): --set dotted.path=value");
  replay->add_option("--out,-o", replay_out, "Where replay.csv goes (default RUN_DIR/replay-COMPONENT)")
      ->check(usable_output_directory());

  CLI::App* recover = app.add_subcommand(
      "recover", "Give an MCAP recording cut by a full disk or a kill its summary back, so indexed readers open it");
  std::string recover_file, recover_out;
  recover->add_option("file", recover_file, "The cut recording (e.g. RUN_DIR/recording.mcap)")
      ->required()
      ->check(CLI::ExistingFile);
  recover->add_option("--out,-o", recover_out, "Write the recovered file here (default: replace FILE once complete)");

  CLI::App* report = app.add_subcommand("report", "Render DIR/report.html and DIR/runs.csv of a campaign again");
  report->add_option("dir", campaign_args.report_dir, "Campaign output directory")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help is a ParseError with exit code 0; every real one is a
    // configuration error: exit 2 (CLI11's own codes are 100 and up).
    return app.exit(e) == 0 ? 0 : kExitConfig;
  }
  try {
    if (*run) return cmd_run(*run, run_args);
    if (*launch) return cmd_launch(*launch, launch_args);
    if (*component) return cmd_component(*component, component_args);
    if (*process) return cmd_component(*process, process_args);
    if (*validate) return cmd_validate(*validate, validate_args);
    if (*components) return cmd_components();
    if (*security_init) return cmd_security_init(*security_init, security_args, security_options);
    if (*campaign) {
      if (*merge) return cmd_campaign_merge(campaign_args);
      if (campaign_args.file.empty())
        throw sbw::ConfigError("sbw campaign FILE --out DIR (or: sbw campaign merge --out DIR SHARD_DIR...)");
      return cmd_campaign(campaign_args);
    }
    if (*replay) {
      sbw::ReplayOptions o;
      o.run_dir = replay_dir;
      o.component = replay_component_name;
      o.out_dir = replay_out;
      for (const std::string& set : replay_sets) o.overrides.push_back(sbw::Override::parse(set));
      const sbw::ReplayResult r = sbw::replay_component(o, sbw::builtin_components());
      fmt::print("{}", r.text);
      return r.identical() ? 0 : 1;
    }
    if (*recover) {
      const std::string out = recover_out.empty() ? recover_file : recover_out;
      const sbw::McapRecovery r = sbw::recover_mcap(recover_file, out);
      if (r.was_complete) {
        fmt::print("{}: complete already (it has its summary); nothing written\n", recover_file);
      } else {
        fmt::print("{}: {} messages on {} channels, {} chunks{}, with summary and footer{}\n", out, r.messages,
                   r.channels, r.compression, r.indexed ? " and message indexes" : "",
                   r.dropped_partial_record ? " (the input ended inside a record: left out)" : "");
      }
      return 0;
    }
    if (*report) {
      sbw::campaign::render_report(campaign_args.report_dir);
      fmt::print("{}/report.html, {}/runs.csv\n", campaign_args.report_dir, campaign_args.report_dir);
      return 0;
    }
  } catch (const sbw::ConfigError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return kExitConfig;
  } catch (const sbw::FileWriteError& e) {  // a full disk, a read-only directory: the run failed
    fmt::print(stderr, "error: {}\n", e.what());
    return sbw::kExitFailed;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return kExitError;
  }
  return kExitError;
}
