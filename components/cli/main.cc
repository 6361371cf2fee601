// sbw: run, launch, validate, replay and campaign steer-by-wire deployments.
// Every subcommand's options are declared in one function below, and `sbw
// --help` / `sbw SUBCOMMAND --help` list them; the README has the synopsis.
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
#include <functional>

#include "builtin/builtin.h"
#include "campaign/campaign_file.h"
#include "campaign/campaign_runner.h"
#include "deployment/deployment.h"
#include "host/host_measurement.h"
#include "launch/component_process.h"
#include "launch/crash_report.h"
#include "launch/launcher.h"
#include "launch/replay.h"
#include "launch/security_init.h"
#include "recorder/live_server.h"
#include "recording/mcap_recovery.h"
#include "run/exit_codes.h"
#include "run/run.h"
#include "runtime/atomic_file.h"
#include "runtime/config_file.h"

#ifndef SBW_VERSION
#define SBW_VERSION "unknown"
#endif

namespace {

using sbw::kExitConfig;
using sbw::kExitError;

std::atomic<bool> g_stop{false};
std::atomic<int> g_stop_signal{0};

extern "C" void on_stop_signal(int sig) {
  g_stop_signal.store(sig);
  g_stop.store(true);
}

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

constexpr const char* kExitCodes =
    "Exit codes: 0 completed inside the funnel; 5 completed, the tracking error left the funnel; 3 diverged; "
    "4 failed (a process died, a file could not be written, interrupted); 2 configuration error (nothing ran); "
    "1 any other error. Results are written for 0, 3, 4 and 5. Campaigns: 0 every run stored, 4 interrupted "
    "(the same command resumes). Replay: 0 identical, 1 differing, 2 refused. See README.md and docs/.";

// Run from the repository's root; tests/tour_test.sh runs each of them.
constexpr const char* kExamples =
    "Examples (from the repository's root):\n"
    "  sbw run deployment/paper.yaml --out runs/paper\n"
    "  sbw run deployment/paper.yaml --out runs/short --duration 5 --set components.controller.params.c=[12,20]\n"
    "  sbw validate deployment/paper-distributed.yaml\n"
    "  sbw launch deployment/paper-hil.yaml --out runs/hil --duration 5\n"
    "  sbw campaign deployment/campaigns/compensation.yaml --dry-run\n"
    "  sbw components";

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
  uint64_t run_nonce = 0;               // launch/process/component: mixed into the run id (0: none / random per launch)
  std::string live;                     // --live [ADDRESS:]PORT: the recorder serves a Foxglove live view
  double live_rate = 1.0;               // --live-rate: a watched lockstep run at this many times real time (0: unpaced)
  std::string golden, save_trajectory;  // the metrics component's trajectory files (campaigns)
  bool wakeup_probe = false;            // launch: the machine's wake-ups beside a real-time run
};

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

struct ReplayArgs {
  std::string run_dir, component, out_dir;
  std::vector<std::string> sets;
};

struct RecoverArgs {
  std::string file, out;
};

// --- option groups --------------------------------------------------------------------------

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

// --set PATH=VALUE, repeatable: one value per --set (the next word is a positional again).
void add_set_option(CLI::App& cmd, std::vector<std::string>& sets, const char* what = "the deployment") {
  cmd.add_option("--set", sets,
                 fmt::format("Override one value of {}: --set dotted.path=value (repeatable; YAML value), e.g. "
                             "--set components.plant.params.substeps=20",
                             what))
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

// --seed, --duration, --domain-id, --quiet: the same on every subcommand that runs.
void add_run_overrides(CLI::App& cmd, RunArgs& a) {
  cmd.add_option("--seed", a.seed, "Override the deployment's seed (an integer in [0, 2^63-1])");
  cmd.add_option("--duration", a.duration, "Override the simulated duration [s] (> 0, at most 10^8 steps)");
  cmd.add_option("--domain-id", a.domain_id, "Override dds.domain_id, 0-232 (kept in the resolved deployment)");
  cmd.add_flag("--quiet,-q", a.quiet, "No progress output");
  add_set_option(cmd, a.sets);
}

// --live on run, launch, component and process (not part of the deployment:
// watching a run does not change it, nor its hashes).
void add_live_option(CLI::App& cmd, RunArgs& a) {
  cmd.add_option("--live", a.live,
                 "Serve a live view for Foxglove (WebSocket, ws://ADDRESS:PORT) from the recorder during the run; "
                 "[ADDRESS:]PORT, address 127.0.0.1 unless given. A lockstep run is paced to real time while "
                 "watched (--live-rate)")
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
  cmd.add_option("--live-rate", a.live_rate,
                 "With --live, in lockstep: run at most this many times real time, so that the view moves "
                 "(default 1; 0: as fast as it goes, the view then sees little); real time is real time")
      ->check(CLI::NonNegativeNumber);
}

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

// --- from the arguments to the library ---------------------------------------------------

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

// The component files (BuildContext::files) these options give.
std::map<std::string, std::string> component_files(const RunArgs& a) {
  std::map<std::string, std::string> files;
  if (!a.live.empty()) files["live"] = a.live;
  if (!a.golden.empty()) files["golden"] = a.golden;
  if (!a.save_trajectory.empty()) files["save_trajectory"] = a.save_trajectory;
  return files;
}

std::string self_executable() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw std::runtime_error("cannot find the sbw executable (/proc/self/exe)");
  return std::string(buf, static_cast<std::size_t>(n));
}

// A deployment given where a campaign is expected, or the other way round:
// the error says which command takes it ("" where the file is neither).
std::string other_kind_hint(const std::string& path, bool want_deployment) {
  try {
    const YAML::Node root =
        sbw::load_config_yaml(sbw::read_config_file(path, "file"), sbw::ConfigLocation{path, "", 0});
    if (!root.IsMap()) return "";
    if (want_deployment && root["base"] && (root["axes"] || root["variants"]))
      return fmt::format("\n  {} is a campaign file: run it with `sbw campaign {} --out DIR`", path, path);
    if (!want_deployment && root["components"])
      return fmt::format("\n  {} is a deployment file: run it with `sbw run {} --out DIR`", path, path);
  } catch (const std::exception&) {
  }
  return "";
}

sbw::Deployment load(const CLI::App& cmd, const RunArgs& a) {
  try {
    return sbw::load_deployment(a.deployment, sbw::builtin_components(), overrides_from(cmd, a));
  } catch (const sbw::ConfigError& e) {
    throw sbw::ConfigError(std::string(e.what()) + other_kind_hint(a.deployment, true));
  }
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

// --- the subcommands ------------------------------------------------------------------------

int cmd_run(const CLI::App& cmd, const RunArgs& a) {
  const sbw::Deployment d = load(cmd, a);
  install_stop_handlers();
  sbw::RunOptions options;
  options.out_dir = a.out_dir;
  options.stop = &g_stop;
  options.stop_signal = &g_stop_signal;
  options.files = component_files(a);
  if (!a.live.empty()) options.pace_rate = a.live_rate;
  if (!a.quiet)
    options.progress = [](int64_t done, int64_t total) {
      spdlog::info("step {}/{} ({:.0f} %)", done, total,
                   100.0 * static_cast<double>(done) / static_cast<double>(total));
    };
  if (d.transport != "local")
    spdlog::info(
        "'{}' is a transport: {} deployment: sbw run runs every component in this process "
        "(sbw launch runs one process per component)",
        d.name, d.transport);
  const sbw::RunReport r = sbw::run_deployment(d, sbw::builtin_components(), options);
  fmt::print("{}", sbw::summary_text(d, r));
  print_result_files(a.out_dir, r);
  return sbw::exit_code_of(r.verdict());
}

int cmd_launch(const CLI::App& cmd, const RunArgs& a) {
  const sbw::Deployment d = load(cmd, a);
  install_stop_handlers();
  sbw::LaunchOptions o;
  o.announce = !a.quiet;
  o.out_dir = a.out_dir;
  o.host = a.host;
  o.executable = self_executable();
  o.stop = &g_stop;
  o.stop_signal = &g_stop_signal;
  o.run_nonce = a.run_nonce;
  o.live = a.live;
  o.live_rate = a.live_rate;
  o.status_line = !a.quiet;
  o.golden = a.golden;
  o.save_trajectory = a.save_trajectory;
  o.wakeup_probe = a.wakeup_probe;
  const sbw::LaunchReport r = sbw::launch_deployment(d, sbw::builtin_components(), sbw::builtin_transports(), o);
  fmt::print("{}", sbw::summary_text(d, r.run));
  if (r.launch_to_step0_seconds >= 0) fmt::print("  launch to step 0: {:.3f} s\n", r.launch_to_step0_seconds);
  fmt::print("{}", sbw::host_figures_text(r.host, total_deadline_misses(r.run)));
  print_result_files(a.out_dir, r.run);
  return r.exit_code;
}

int cmd_component(const CLI::App& cmd, const RunArgs& a) {
  const sbw::Deployment d = load(cmd, a);
  install_stop_handlers();
  sbw::ComponentProcessOptions o;
  o.name = a.component;
  o.is_process = a.is_process;
  o.out_dir = a.out_dir;
  o.progress = !a.quiet;
  o.stop = &g_stop;
  o.run_nonce = a.run_nonce;
  o.files = component_files(a);
  o.pace_rate = a.live.empty() ? 0 : a.live_rate;
  return sbw::run_component_process(d, sbw::builtin_components(), sbw::builtin_transports(), o);
}

int cmd_validate(const CLI::App& cmd, const RunArgs& a) {
  const sbw::Deployment d = load(cmd, a);
  // Building and wiring the components checks ports, types and same-step cycles too.
  const std::vector<std::string> order = sbw::check_wiring(d, sbw::builtin_components());
  fmt::print(
      "{}: ok: '{}', {} components, {} steps of {} ns, deployment hash {:016x}, scenario hash {:016x}\n"
      "  execution order: {}\n",
      a.deployment, d.name, order.size(), d.steps, d.period_ns, d.hash, d.scenario_hash, fmt::join(order, " -> "));
  return 0;
}

int cmd_security_init(const CLI::App& cmd, const RunArgs& a, const sbw::SecurityInitOptions& options) {
  const sbw::Deployment d = load(cmd, a);
  const sbw::SecurityInitResult r = sbw::init_security(d, sbw::builtin_components(), options);
  fmt::print(
      "{}: DDS Security files of '{}' written to {}\n  CA: ca.cert.pem; governance-encrypt.p7s, -sign.p7s, "
      "-none.p7s (the deployment uses: {})\n  identities and permissions of {} processes: {}\n"
      "  private keys, to keep off shared storage and out of version control: ca.key.pem and one "
      "PROCESS.key.pem each\n",
      a.deployment, d.name, r.directory, d.dds.security.protection, r.processes.size(), fmt::join(r.processes, ", "));
  if (!d.dds.security.enabled)
    fmt::print("  note: dds.security.enabled is false in this deployment: its runs do not use these files\n");
  return 0;
}

void parse_shard(const std::string& shard, sbw::campaign::CampaignOptions& o) {
  if (shard.empty()) return;
  long long i = -1, n = -1;
  char tail = 0;
  if (std::sscanf(shard.c_str(), "%lld/%lld%c", &i, &n, &tail) != 2 || n < 1 || i < 0 || i >= n)
    throw sbw::ConfigError(fmt::format("--shard {}: must be I/N with 0 <= I < N, e.g. 0/4", shard));
  o.shard = i;
  o.shards = n;
}

sbw::campaign::CampaignSpec load_campaign(const std::string& file) {
  try {
    return sbw::campaign::load_campaign(file, sbw::builtin_components());
  } catch (const sbw::ConfigError& e) {
    throw sbw::ConfigError(std::string(e.what()) + other_kind_hint(file, false));
  }
}

int cmd_campaign_dry_run(const sbw::campaign::CampaignSpec& c, const CampaignArgs& a,
                         const sbw::campaign::CampaignOptions& o) {
  const sbw::campaign::CampaignPlan p = sbw::campaign::check_campaign(c, sbw::builtin_components(), o.shard, o.shards);
  std::string variants;
  for (const auto& [v, n] : p.per_variant) variants += fmt::format("{}{} {}", variants.empty() ? "" : ", ", v, n);
  fmt::print("{}: {} runs ({} golden; {} points x {} repeats per variant: {}){}; every deployment is valid\n", c.name,
             p.total, p.golden, p.points, c.repeat, variants,
             o.shards > 1 ? fmt::format("; shard {}: {} runs", a.shard, p.in_shard) : "");
  return 0;
}

int cmd_campaign(const CampaignArgs& a) {
  if (a.file.empty())
    throw sbw::ConfigError("sbw campaign FILE --out DIR (or: sbw campaign merge --out DIR SHARD_DIR...)");
  const sbw::campaign::CampaignSpec c = load_campaign(a.file);
  sbw::campaign::CampaignOptions o;
  parse_shard(a.shard, o);
  if (a.dry_run) return cmd_campaign_dry_run(c, a, o);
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
  fmt::print("{}: {} runs: {} run now ({}), {} stored before; {:.1f} s{}\n", c.name, r.total, r.ran,
             sbw::campaign::verdict_counts(r.verdicts), r.already_stored, r.wall_seconds,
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

int cmd_report(const CampaignArgs& a) {
  const std::string db = a.report_dir + "/" + sbw::campaign::kDatabaseFile;
  if (!std::filesystem::is_directory(a.report_dir))
    throw sbw::ConfigError(
        fmt::format("{}: no such directory (sbw report renders the report of a campaign's --out)", a.report_dir));
  if (!std::filesystem::exists(db))
    throw sbw::ConfigError(fmt::format(
        "{} is not a campaign directory (no {}): sbw report renders a campaign's report; a run's figures are in its "
        "summary.json, and scripts/plot_run.py {} draws them",
        a.report_dir, sbw::campaign::kDatabaseFile, a.report_dir));
  sbw::campaign::render_report(a.report_dir);
  fmt::print("{}/report.html, {}/runs.csv\n", a.report_dir, a.report_dir);
  return 0;
}

int cmd_replay(const ReplayArgs& a) {
  sbw::ReplayOptions o;
  o.run_dir = a.run_dir;
  o.component = a.component;
  o.out_dir = a.out_dir;
  for (const std::string& set : a.sets) o.overrides.push_back(sbw::Override::parse(set));
  const sbw::ReplayResult r = sbw::replay_component(o, sbw::builtin_components());
  fmt::print("{}", r.text);
  return r.identical() ? 0 : 1;
}

int cmd_recover(const RecoverArgs& a) {
  const std::string out = a.out.empty() ? a.file : a.out;
  const sbw::McapRecovery r = sbw::recover_mcap(a.file, out);
  if (r.was_complete) {
    fmt::print("{}: complete already (it has its summary); nothing written\n", a.file);
  } else {
    fmt::print("{}: {} messages on {} channels, {} chunks{}, with summary and footer{}\n", out, r.messages, r.channels,
               r.compression, r.indexed ? " and message indexes" : "",
               r.dropped_partial_record ? " (the input ended inside a record: left out)" : "");
  }
  return 0;
}

int cmd_components() {
  const auto& reg = sbw::builtin_components();
  for (const std::string& n : reg.names()) fmt::print("{:16} {}\n", n, reg.find(n)->summary);
  return 0;
}

// --- the command line -----------------------------------------------------------------------

// A subcommand and what runs it once the command line is parsed.
struct Command {
  CLI::App* app;
  std::function<int()> run;
};

Command run_command(CLI::App& app, RunArgs& a) {
  CLI::App* cmd = app.add_subcommand("run", "Run a deployment in one process and write its results");
  cmd->add_option("deployment", a.deployment, "Deployment YAML file")->required();
  cmd->add_option("--out,-o", a.out_dir, "Output directory (created if missing)")
      ->required()
      ->check(usable_output_directory());
  add_run_overrides(*cmd, a);
  add_live_option(*cmd, a);
  add_trajectory_options(*cmd, a);
  return {cmd, [cmd, &a] { return cmd_run(*cmd, a); }};
}

Command launch_command(CLI::App& app, RunArgs& a) {
  CLI::App* cmd =
      app.add_subcommand("launch", "Run a deployment as one process per component (or process group) over DDS");
  cmd->add_option("deployment", a.deployment, "Deployment YAML file (transport: dds)")->required();
  cmd->add_option("--out,-o", a.out_dir, "Output directory (created if missing)")
      ->required()
      ->check(usable_output_directory());
  cmd->add_option("--host", a.host, "Start only the components placed on this host of the deployment");
  cmd->add_option("--run-nonce", a.run_nonce,
                  "Run-id nonce of the children (default: random; with --host: 0, or give every host's launch the "
                  "same)");
  add_run_overrides(*cmd, a);
  add_live_option(*cmd, a);
  add_trajectory_options(*cmd, a);
  cmd->add_flag("--wakeup-probe", a.wakeup_probe,
                "Real time: a launcher thread per CPU measures the machine's own wake-ups at 1 kHz beside the run "
                "(host_cpu.csv's probe columns, summary.json's wakeup_probe, wakeup_probe.csv); it costs a "
                "wake-up a millisecond per CPU");
  return {cmd, [cmd, &a] { return cmd_launch(*cmd, a); }};
}

Command process_command(CLI::App& app, RunArgs& a, bool is_process) {
  a.is_process = is_process;
  CLI::App* cmd = is_process ? app.add_subcommand("process",
                                                  "Run one process of a deployment (the components with that "
                                                  "`process:`), over DDS")
                             : app.add_subcommand("component",
                                                  "Run one component of a deployment (with the others of its "
                                                  "process, if grouped), over DDS");
  cmd->add_option("name", a.component,
                  is_process ? "Process name in the deployment" : "Component name in the deployment")
      ->required();
  add_process_options(*cmd, a);
  return {cmd, [cmd, &a] { return cmd_component(*cmd, a); }};
}

Command validate_command(CLI::App& app, RunArgs& a) {
  CLI::App* cmd = app.add_subcommand("validate", "Check a deployment file (keys, values, wiring) without running");
  cmd->add_option("deployment", a.deployment, "Deployment YAML file")->required();
  add_set_option(*cmd, a.sets);
  return {cmd, [cmd, &a] { return cmd_validate(*cmd, a); }};
}

Command security_command(CLI::App& app, RunArgs& a, sbw::SecurityInitOptions& o) {
  CLI::App* security = app.add_subcommand("security", "DDS Security files of a deployment (docs/security.md)");
  security->require_subcommand(1);
  CLI::App* init = security->add_subcommand(
      "init",
      "Make a development CA, one identity per process and the signed governance and permissions "
      "documents (from the deployment's wiring) in dds.security.directory");
  init->add_option("deployment", a.deployment, "Deployment YAML file")->required();
  add_set_option(*init, a.sets);
  init->add_flag("--force", o.force,
                 "Replace existing files (a new CA), and write private keys inside a git work tree");
  init->add_option("--days", o.valid_days, "Validity of certificates and permissions")->check(CLI::Range(1, 36500));
  return {init, [init, &a, &o] { return cmd_security_init(*init, a, o); }};
}

std::vector<Command> campaign_commands(CLI::App& app, CampaignArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "campaign",
      "Run a fault-injection campaign (docs/campaigns.md): all its runs, stored in DIR/campaign.sqlite; "
      "killed and started again, it resumes");
  cmd->add_option("file", a.file, "Campaign YAML file");
  cmd->add_option("--out,-o", a.out_dir, "Output directory (database, report)")->check(usable_output_directory());
  cmd->add_option("--jobs,-j", a.jobs, "Worker processes (default: the campaign's, else the cores)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--shard", a.shard, "Run only shard I of N (I/N), into its own database");
  cmd->add_flag("--quiet,-q", a.quiet, "No progress output");
  cmd->add_flag("--no-report", a.no_report, "Do not render report.html at the end");
  cmd->add_flag("--dry-run", a.dry_run,
                "Check the file and every run's deployment, print how many runs there are; run nothing");
  CLI::App* merge = cmd->add_subcommand("merge", "Join the databases of shards of one campaign");
  merge->add_option("--out,-o", a.merge_out, "Output directory")->required();
  merge->add_option("shards", a.merge_dirs, "Shard output directories")->required();
  merge->add_flag("--no-report", a.no_report, "Do not render report.html");
  CLI::App* report = app.add_subcommand("report", "Render DIR/report.html and DIR/runs.csv of a campaign again");
  report->add_option("dir", a.report_dir, "Campaign output directory")->required();
  // merge first: a campaign command with `merge` given runs the merge.
  return {{merge, [&a] { return cmd_campaign_merge(a); }},
          {cmd, [&a] { return cmd_campaign(a); }},
          {report, [&a] { return cmd_report(a); }}};
}

Command replay_command(CLI::App& app, ReplayArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "replay", "Run one component of a recorded run (MCAP) again against its recorded inputs; compare its outputs");
  cmd->add_option("run_dir", a.run_dir, "Output directory of a run recorded as MCAP")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--component,-c", a.component, "The component to replay")->required();
  add_set_option(*cmd, a.sets, "the run's deployment (e.g. a gain)");
  cmd->add_option("--out,-o", a.out_dir, "Where replay.csv goes (default RUN_DIR/replay-COMPONENT)")
      ->check(usable_output_directory());
  return {cmd, [&a] { return cmd_replay(a); }};
}

Command recover_command(CLI::App& app, RecoverArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "recover", "Give an MCAP recording cut by a full disk or a kill its summary back, so indexed readers open it");
  cmd->add_option("file", a.file, "The cut recording (e.g. RUN_DIR/recording.mcap)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out,-o", a.out, "Write the recovered file here (default: replace FILE once complete)");
  return {cmd, [&a] { return cmd_recover(a); }};
}

// `sbw runn ...`: CLI11 says only "A subcommand is required"; name the word and the commands.
bool unknown_subcommand(const CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return false;
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands({})) {
    names.push_back(sub->get_name());
    if (sub->get_name() == argv[1]) return false;
  }
  fmt::print(stderr, "error: unknown command '{}' (commands: {}; sbw --help)\n", argv[1], fmt::join(names, ", "));
  return true;
}

int dispatch(const std::vector<Command>& commands) {
  try {
    for (const Command& c : commands)
      if (*c.app) return c.run();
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

}  // namespace

int main(int argc, char** argv) {
  sbw::install_crash_report();
  CLI::App app{"sbw " SBW_VERSION ": deterministic steer-by-wire component system (README.md, docs/README.md)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "sbw " SBW_VERSION);
  app.footer(std::string(kExamples) + "\n\n" + kExitCodes);
  RunArgs run_args, launch_args, component_args, process_args, validate_args, security_args;
  sbw::SecurityInitOptions security_options;
  CampaignArgs campaign_args;
  ReplayArgs replay_args;
  RecoverArgs recover_args;
  std::vector<Command> commands = {run_command(app, run_args), launch_command(app, launch_args),
                                   process_command(app, component_args, false),
                                   process_command(app, process_args, true), validate_command(app, validate_args)};
  CLI::App* components = app.add_subcommand("components", "List the component types a deployment can use");
  commands.push_back({components, [] { return cmd_components(); }});
  commands.push_back(security_command(app, security_args, security_options));
  for (Command& c : campaign_commands(app, campaign_args)) commands.push_back(c);
  commands.push_back(replay_command(app, replay_args));
  commands.push_back(recover_command(app, recover_args));
  if (unknown_subcommand(app, argc, argv)) return kExitConfig;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are ParseErrors with exit code 0; every real one
    // is a configuration error: exit 2 (CLI11's own codes are 100 and up).
    return app.exit(e) == 0 ? 0 : kExitConfig;
  }
  return dispatch(commands);
}
