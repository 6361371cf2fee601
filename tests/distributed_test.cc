// Distributed runs: every component in its own process over Fast DDS.
// Each test uses its own DDS domain id, so tests can run in parallel.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "launch/component_process.h"
#include "launch/process_planner.h"
#include "run/result_json.h"
#include "launch/result_merge.h"
#include "recording/mcap_reader.h"
#include "test_support/deployments.h"
#include "test_support/processes.h"

namespace sbw {
namespace {

using Clock = std::chrono::steady_clock;

struct Launch {
  int status = -1;
  std::string dir;
  nlohmann::json summary;
  std::string log;
};

Launch launch(const std::string& deployment, int domain, const std::vector<std::string>& extra = {},
              double timeout_s = 240) {
  Launch l;
  l.dir = testing::make_temp_dir("launch_d" + std::to_string(domain));
  std::vector<std::string> argv = {
      SBW_BINARY, "launch", deployment, "--out", l.dir, "--domain-id", std::to_string(domain), "--quiet"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  l.status = testing::wait_process(testing::start_process(argv, l.dir + "/launch.log"), timeout_s);
  l.log = testing::read_file(l.dir + "/launch.log");
  if (std::filesystem::exists(l.dir + "/summary.json"))
    l.summary = nlohmann::json::parse(testing::read_file(l.dir + "/summary.json"));
  return l;
}

// deployment/FILE run in one process (`transport: local`): what its launch
// must give, bit for bit, in lockstep.
std::string one_process_recording(const std::string& file, double duration, Overrides more = {}) {
  const std::string dir = testing::make_temp_dir("one_process");
  Overrides o = {set_duration(duration), {"transport", "local"}};
  o.insert(o.end(), more.begin(), more.end());
  run_deployment(testing::load_repo_deployment(file, o), builtin_components(), RunOptions{dir, {}});
  std::string text = testing::read_file(dir + "/recording.csv");
  std::filesystem::remove_all(dir);
  return text;
}

// The built-in component types, each counting the components it builds.
ComponentRegistry counting_registry(std::map<std::string, int>& built) {
  const ComponentRegistry& builtin = builtin_components();
  ComponentRegistry r;
  for (const std::string& name : builtin.names()) {
    ComponentType t = *builtin.find(name);
    t.create = [create = t.create, &built](const std::string& n, const ParamsBase& p, const BuildContext& c) {
      ++built[n];
      return create(n, p, c);
    };
    r.add(std::move(t));
  }
  for (const std::string& kind : builtin.fault_kind_names()) r.add_fault_kind(*builtin.find_fault_kind(kind));
  return r;
}

void expect_each_built_once(const Deployment& d, const std::map<std::string, int>& built, const std::string& what) {
  EXPECT_EQ(built.size(), d.components.size()) << what;
  for (const ComponentSpec& c : d.components) {
    auto it = built.find(c.name);
    EXPECT_EQ(it == built.end() ? 0 : it->second, 1) << what << ": component '" << c.name << "'";
  }
}

// The wiring is checked and the loop planned and run from one build of the
// components: a one-process run, the launcher's checks and one process of a
// launch each build every component of the deployment exactly once.
TEST(Distributed, EachComponentIsBuiltOnceInARunACheckAndAComponentProcess) {
  std::map<std::string, int> built;
  const ComponentRegistry registry = counting_registry(built);

  const Deployment one = testing::load_repo_deployment("paper.yaml", {set_duration(0.2)});
  const std::string dir = testing::make_temp_dir("built_once");
  ASSERT_TRUE(run_deployment(one, registry, RunOptions{dir + "/run", {}}).outcome.completed());
  expect_each_built_once(one, built, "sbw run");

  const Deployment d =
      testing::load_repo_deployment("paper-distributed.yaml", {{"dds.domain_id", "71"}, {"dds.match_timeout", "1"}});
  built.clear();
  check_wiring(d, registry);
  expect_each_built_once(d, built, "the wiring check");
  built.clear();
  map_topics(d, registry);
  expect_each_built_once(d, built, "the launcher's topic map");

  // No peer comes: the process builds, plans, waits 1 s and fails (exit 4).
  built.clear();
  ComponentProcessOptions options;
  options.name = "controller";
  options.out_dir = dir + "/process";
  EXPECT_EQ(run_component_process(d, registry, builtin_transports(), options), 4);
  expect_each_built_once(d, built, "sbw component controller");
  std::filesystem::remove_all(dir);
}

// The merged report counts the steps the processes ran, not the recording's
// rows: a live real-time recorder writes its first row only once each input
// has delivered, and a run whose every process did all 1000 steps must not
// read "completed after 993 of 1000 steps". No
// process is started: the per-process results are written here.
TEST(Distributed, TheMergedReportCountsTheProcessesStepsNotTheRecordingsRows) {
  const Deployment d = testing::load_repo_deployment("paper-hil.yaml", {{"duration", "1.0"}, {"mode", "realtime"}});
  const std::string dir = testing::make_temp_dir("merge_rows");
  auto result = [&](const std::string& process, int64_t steps, int64_t rows) {
    Json j;
    j["process"] = process;
    RunOutcome o;
    o.steps_completed = steps;
    write_outcome(j, o);
    j["steps_completed"] = steps;
    RunResults r;
    if (rows >= 0) r.recording = RecordingResult{dir + "/recording.csv", "csv", rows};
    j["results"] = results_json(r);
    const std::string file = dir + "/" + process + ".json";
    std::ofstream(file) << j.dump();
    return file;
  };
  const std::vector<ChildExit> exits = {{"rig", 0}, {"ecu", 0}, {"logger", 0}};
  const MergedRun merged =
      merge_process_results(d, exits, {result("rig", 1000, -1), result("ecu", 1000, -1), result("logger", 1000, 993)});
  EXPECT_TRUE(merged.report.outcome.completed());
  EXPECT_EQ(merged.report.outcome.steps_completed, 1000);
  ASSERT_TRUE(merged.report.results.recording.has_value());
  EXPECT_EQ(merged.report.results.recording->rows, 993);
  const std::string text = summary_text(d, merged.report);
  EXPECT_NE(text.find("after 1000 of 1000 steps"), std::string::npos) << text;
  EXPECT_NE(text.find("recording: 993 rows for 1000 steps"), std::string::npos) << text;
  // A process that stopped early still shortens the run.
  const MergedRun short_run =
      merge_process_results(d, exits, {result("rig", 1000, -1), result("ecu", 700, -1), result("logger", 1000, 993)});
  EXPECT_EQ(short_run.report.outcome.steps_completed, 700);
  std::filesystem::remove_all(dir);
}

// A recorder's process killed with SIGKILL leaves its MCAP recording cut back
// to its last chunk, without a summary; the launcher gives the summary back
// before it reports (docs/recordings.md, "sbw recover"), so Foxglove opens it.
TEST(Distributed, TheLauncherGivesAKilledRecordersMcapFileItsSummaryBack) {
  const std::string dir = testing::make_temp_dir("killed_recorder");
  const pid_t launcher = testing::start_process(
      {SBW_BINARY, "launch", testing::repo_deployment_path("paper-hil.yaml"), "--out", dir + "/out", "--domain-id",
       "37", "--duration", "3000", "--set", "components.recorder.params.format=mcap", "--quiet"},
      dir + "/launch.log");
  const std::string mcap = dir + "/out/recording.mcap";
  testing::wait_for_file(mcap, 1'500'000, 60);  // a few chunks
  const std::vector<pid_t> logger = testing::find_processes_not_forked({"process", "logger", "--out", dir + "/out"});
  if (logger.size() != 1u) kill(launcher, SIGTERM);
  ASSERT_EQ(logger.size(), 1u) << testing::read_file(dir + "/launch.log");
  ASSERT_EQ(kill(logger[0], SIGKILL), 0);
  const int status = testing::wait_process(launcher, 60);
  const std::string log = testing::read_file(dir + "/launch.log");
  ASSERT_TRUE(WIFEXITED(status)) << log;
  EXPECT_EQ(WEXITSTATUS(status), 4) << log;
  EXPECT_NE(log.find("was cut short (its recorder stopped before closing it); recovered with its summary"),
            std::string::npos)
      << log;
  // Complete now: it reads strictly up to its Data End record, summary and footer after it.
  std::map<uint16_t, McapChannelInfo> channels;
  McapStream stream(mcap, channels);
  McapMessageView m;
  uint64_t messages = 0;
  while (stream.next(m)) ++messages;
  EXPECT_TRUE(stream.reached_data_end());
  EXPECT_GT(messages, 10'000u);
  EXPECT_GE(channels.size(), 9u);
  EXPECT_TRUE(testing::find_processes({"--deployment", "--out", dir + "/out"}).empty());
  std::filesystem::remove_all(dir);
}

TEST(Distributed, PaperScenarioOverDdsIsByteIdenticalToOneProcess) {
  const std::string file = testing::repo_deployment_path("paper-distributed.yaml");
  Launch l = launch(file, 21);
  ASSERT_TRUE(WIFEXITED(l.status) && WEXITSTATUS(l.status) == 0) << l.log;
  EXPECT_EQ(l.summary["outcome"], "completed");
  EXPECT_EQ(l.summary["steps_completed"], 30000);
  EXPECT_EQ(l.summary["processes"].size(), 7u) << "one process per component";
  for (const auto& p : l.summary["processes"]) EXPECT_EQ(p["rejected_samples"], 0) << p.dump();
  const std::string distributed = testing::read_file(l.dir + "/recording.csv");
  const std::string local = one_process_recording("paper-distributed.yaml", 30.0);
  EXPECT_EQ(distributed.size(), local.size());
  EXPECT_TRUE(distributed == local) << "recordings differ";
  // Nothing left behind.
  EXPECT_TRUE(testing::find_processes({"--deployment", "--out", l.dir}).empty());
  EXPECT_TRUE(testing::dds_shm_port_files(21).empty());
  std::filesystem::remove_all(l.dir);
}

TEST(Distributed, ComponentsGroupedInThreeProcessesGiveTheSameBits) {
  // deployment/paper-hil.yaml: rig (plant, sensor), ecu (reference, observer,
  // controller, fault_injector), logger (recorder).
  Launch l = launch(testing::repo_deployment_path("paper-hil.yaml"), 28, {"--duration", "10"});
  ASSERT_TRUE(WIFEXITED(l.status) && WEXITSTATUS(l.status) == 0) << l.log;
  ASSERT_EQ(l.summary["processes"].size(), 3u);
  for (const auto& p : l.summary["processes"]) {
    if (p["process"] == "ecu") {
      EXPECT_EQ(p["components"], nlohmann::json({"reference", "observer", "controller", "fault_injector"}));
    }
  }
  EXPECT_TRUE(testing::read_file(l.dir + "/recording.csv") == one_process_recording("paper-hil.yaml", 10.0));
  std::filesystem::remove_all(l.dir);
}

// Sensor and communication faults act where samples are delivered, in the
// consumer's process: over DDS they give the bits of one process.
// Cyclone DDS behind the same transport (dds.implementation): the seven
// processes of paper-distributed.yaml and the three of paper-hil.yaml give
// the bits of one process.
TEST(Distributed, CycloneDdsGivesTheBitsOfOneProcess) {
  const std::string local = one_process_recording("paper-distributed.yaml", 10.0);
  for (const auto& [deployment, domain] : {std::pair{"paper-distributed.yaml", 50}, std::pair{"paper-hil.yaml", 51}}) {
    Launch l = launch(testing::repo_deployment_path(deployment), domain,
                      {"--duration", "10", "--set", "dds.implementation=cyclonedds"});
    ASSERT_TRUE(WIFEXITED(l.status) && WEXITSTATUS(l.status) == 0) << deployment << "\n" << l.log;
    for (const auto& p : l.summary["processes"]) EXPECT_EQ(p["dds_implementation"], "cyclonedds") << p.dump();
    EXPECT_TRUE(testing::read_file(l.dir + "/recording.csv") == local) << deployment << ": recordings differ";
    std::filesystem::remove_all(l.dir);
  }
}

// dds.batch_writes (Cyclone DDS): a process's samples leave when it next
// waits. In lockstep the reference waits only at its lookahead gate (a report
// of the controller every lookahead/2 = 8 steps), so its steps leave in
// batches; every process of the loop waits for its input each step and sends
// each sample as it did without batching. The bits stay those of one process.
TEST(Distributed, AProcessAheadOfTheLoopSendsItsStepsInBatchesAndTheBitsStay) {
  Launch l = launch(testing::repo_deployment_path("paper-distributed.yaml"), 14,
                    {"--duration", "10", "--set", "dds.implementation=cyclonedds"});
  ASSERT_TRUE(WIFEXITED(l.status) && WEXITSTATUS(l.status) == 0) << l.log;
  for (const auto& p : l.summary["processes"]) {
    const std::string name = p["process"];
    ASSERT_TRUE(p.contains("batched_writes")) << p.dump();
    const int64_t samples = p["batched_writes"]["samples"], sends = p["batched_writes"]["sends"];
    if (name == "recorder") {  // it reads only
      EXPECT_EQ(samples, 0) << name;
      continue;
    }
    EXPECT_GE(samples, 10000) << name << ": a sample a step at least";
    EXPECT_GE(sends, 1) << name;
    EXPECT_LE(sends, samples) << name;
    if (name == "reference") {
      EXPECT_LE(sends * 4, samples) << name << ": it runs ahead; its steps should leave several at a time";
    } else {
      // A process waits for its next input only after it sent what that input needs.
      EXPECT_GE(sends * 10, samples * 9) << name << ": it waits each step; nearly every sample leaves alone";
    }
  }
  EXPECT_TRUE(testing::read_file(l.dir + "/recording.csv") == one_process_recording("paper-distributed.yaml", 10.0))
      << "recordings differ";
  std::filesystem::remove_all(l.dir);
}

// Both implementations in one run: they put the same bytes on the wire.
TEST(Distributed, ARunMixingFastDdsAndCycloneDdsGivesTheBitsOfOneProcess) {
  Launch l = launch(testing::repo_deployment_path("paper-distributed.yaml"), 52,
                    {"--duration", "10", "--set", "dds.cyclonedds_processes=[plant, controller, recorder]"});
  ASSERT_TRUE(WIFEXITED(l.status) && WEXITSTATUS(l.status) == 0) << l.log;
  for (const auto& p : l.summary["processes"]) {
    const std::string name = p["process"];
    const bool cyclone = name == "plant" || name == "controller" || name == "recorder";
    EXPECT_EQ(p["dds_implementation"], cyclone ? "cyclonedds" : "fastdds") << p.dump();
  }
  EXPECT_TRUE(testing::read_file(l.dir + "/recording.csv") == one_process_recording("paper-distributed.yaml", 10.0))
      << "recordings differ";
  std::filesystem::remove_all(l.dir);
}

TEST(Distributed, FaultsGiveTheSameBitsOverDdsAsInOneProcess) {
  const Overrides faults = {
      {"faults.bias",
       "{kind: sensor.bias, target: measurement.y, schedule: {once: {start: 1.0, duration: 1.0}}, "
       "params: {bias: 0.005}}"},
      {"faults.noise",
       "{kind: sensor.noise, target: measurement.y, schedule: {once: {start: 0.5, duration: 2.0}}, "
       "params: {std: 0.0005}}"},
      {"faults.late",
       "{kind: communication.delay, target: estimate, schedule: {once: {start: 1.5, duration: 1.0}}, "
       "params: {steps: 2}}"},
      {"faults.lossy",
       "{kind: communication.drop, target: actuation, schedule: {once: {start: 2.0, duration: 1.0}}, "
       "params: {probability: 0.2}}"}};
  Launch l = launch(testing::repo_deployment_path("paper-distributed.yaml"), 27, [&] {
    std::vector<std::string> a = {"--duration", "4"};
    for (const std::string& x : testing::set_arguments(faults)) a.push_back(x);
    return a;
  }());
  ASSERT_TRUE(WIFEXITED(l.status) && WEXITSTATUS(l.status) == 0) << l.log;
  const std::string distributed = testing::read_file(l.dir + "/recording.csv");
  const std::string local = one_process_recording("paper-distributed.yaml", 4.0, faults);
  EXPECT_EQ(distributed.size(), local.size());
  EXPECT_TRUE(distributed == local) << "recordings differ";
  EXPECT_NE(local.find("measurement.delivered.y"), std::string::npos);
  // The faults acted, in the consumers' processes: drops of actuation are counted by both its readers.
  EXPECT_GT(l.summary["faults"]["lossy"]["delivery_events"].get<int64_t>(), 100);
  EXPECT_EQ(l.summary["faults"]["late"]["delivery_events"].get<int64_t>(), 1000) << "the controller, 1 s";
  std::filesystem::remove_all(l.dir);
}

// With the recorder live, and run after the run on the logs (which end where
// the plant stopped: the recorder stops there too, and is not the cause).
TEST(Distributed, DivergenceInOneProcessStopsAllCleanly) {
  for (const auto& [observers, domain] : {std::pair{"live", 22}, std::pair{"after_run", 17}}) {
    // The published design as one process per component: the plant diverges at step 1.
    Launch l = launch(testing::repo_deployment_path("paper-as-published.yaml"), domain,
                      {"--set", "transport=dds", "--set", std::string("dds.observers=") + observers}, 120);
    ASSERT_TRUE(WIFEXITED(l.status)) << l.log;
    EXPECT_EQ(WEXITSTATUS(l.status), 3) << observers << "\n" << l.log;
    EXPECT_EQ(l.summary["outcome"], "diverged") << observers;
    EXPECT_EQ(l.summary["stopped_by"], "plant") << observers;
    EXPECT_NE(l.summary["message"].get<std::string>().find("divergence limit"), std::string::npos) << observers;
    const auto rec = testing::read_recording(l.dir + "/recording.csv");
    EXPECT_EQ(rec.rows.size(), 1u) << observers << ": only step 0 completed everywhere";
    std::filesystem::remove_all(l.dir);
  }
}

TEST(Distributed, MissingPeerIsNamedAfterTheBoundedWait) {
  // Start only the plant: it must give up after match_timeout and name who is missing.
  const std::string dir = testing::make_temp_dir("missing_peer");
  const int status = testing::wait_process(
      testing::start_process(
          {SBW_BINARY, "component", "plant", "--deployment", testing::repo_deployment_path("paper-distributed.yaml"),
           "--out", dir, "--domain-id", "23", "--set", "dds.match_timeout=1.5", "--quiet"},
          dir + "/plant.log"),
      60);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 4);
  const auto result = nlohmann::json::parse(testing::read_file(dir + "/processes/plant.json"));
  const std::string msg = result["message"];
  EXPECT_NE(msg.find("'plant' waited 1.5 s for its peers on DDS domain 23"), std::string::npos) << msg;
  EXPECT_NE(msg.find("components not ready: controller, fault_injector, observer, recorder, reference, sensor"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("topic 'actuation': no writer (fault_injector)"), std::string::npos) << msg;
  std::filesystem::remove_all(dir);
}

TEST(Distributed, KilledComponentStopsEveryoneWithinBoundedTimeAndKeepsTheRecording) {
  const std::string file = testing::repo_deployment_path("paper-distributed.yaml");
  const std::string dir = testing::make_temp_dir("kill");
  const pid_t launcher = testing::start_process(
      {SBW_BINARY, "launch", file, "--out", dir, "--domain-id", "24", "--quiet"}, dir + "/launch.log");
  // Wait until the run is well under way (the recording grows in 1024-row chunks).
  const auto until = Clock::now() + std::chrono::seconds(60);
  while (Clock::now() < until) {
    if (std::filesystem::exists(dir + "/recording.csv") &&
        std::filesystem::file_size(dir + "/recording.csv") > 1'500'000)
      break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const auto victims = testing::find_processes({"process", "controller", "--out", dir});
  ASSERT_EQ(victims.size(), 1u) << "the controller process";
  ASSERT_EQ(kill(victims[0], SIGKILL), 0);
  const int status = testing::wait_process(launcher, 60);

  ASSERT_TRUE(WIFEXITED(status)) << testing::read_file(dir + "/launch.log");
  EXPECT_EQ(WEXITSTATUS(status), 4) << "failed";
  const auto summary = nlohmann::json::parse(testing::read_file(dir + "/summary.json"));
  EXPECT_EQ(summary["outcome"], "failed");
  EXPECT_EQ(summary["stopped_by"], "controller");
  EXPECT_NE(summary["message"].get<std::string>().find("killed by signal 9"), std::string::npos) << summary.dump(2);
  // Bounded: every survivor stopped on its own, at a step, on a lost peer -
  // within its input timeout and lease (the launcher would otherwise have
  // terminated it after its grace period: "interrupted"). How long that
  // took is the host's to move (scripts/bench_host_figures.py).
  bool named = false;
  for (const auto& p : summary["processes"]) {
    if (p["process"] == "controller") continue;
    const std::string m = p["message"];
    EXPECT_EQ(p["outcome"], "failed") << p.dump();
    EXPECT_EQ(m.find("interrupted"), std::string::npos) << p["process"] << " was stopped by the launcher: " << m;
    EXPECT_EQ(m.rfind("step ", 0), 0u) << p["process"] << ": " << m;
    // The controller's readers name it.
    if (p["process"] == "fault_injector") {
      named = m.find("'controller'") != std::string::npos;
      EXPECT_TRUE(named) << m;
    }
  }
  EXPECT_TRUE(named);
  // The recording up to the stop is complete and readable: consecutive steps, full rows.
  const auto rec = testing::read_recording(dir + "/recording.csv");
  ASSERT_GT(rec.rows.size(), 1000u);
  EXPECT_LT(rec.rows.size(), 30000u);
  const std::size_t t = rec.column("t");
  for (std::size_t i = 0; i < rec.rows.size(); ++i) ASSERT_NEAR(rec.row(i)[t], 0.001 * static_cast<double>(i), 1e-9);
  EXPECT_EQ(static_cast<int64_t>(rec.rows.size()), summary["rows_recorded"].get<int64_t>());
  // And it is the same as the one-process run up to there.
  const std::string local = one_process_recording("paper-distributed.yaml", 30.0);
  const std::string got = testing::read_file(dir + "/recording.csv");
  EXPECT_EQ(local.compare(0, got.size(), got), 0) << "prefix of the full run";
  // Nothing left running, no shared-memory files left.
  EXPECT_TRUE(testing::find_processes({"--deployment", "--out", dir}).empty());
  EXPECT_TRUE(testing::dds_shm_port_files(24).empty()) << "the survivors' ports, referenced by the killed peer";
  std::filesystem::remove_all(dir);
}

// SIGTERM to a running launcher: it ends with exit 4, "interrupted", and no
// process of the run left. Its summary into `summary`.
void stop_with_sigterm(pid_t launcher, const std::string& dir, nlohmann::json& summary) {
  ASSERT_EQ(kill(launcher, SIGTERM), 0);
  const int status = testing::wait_process(launcher, 30);
  ASSERT_TRUE(WIFEXITED(status)) << testing::read_file(dir + "/launch.log");
  EXPECT_EQ(WEXITSTATUS(status), 4);
  summary = nlohmann::json::parse(testing::read_file(dir + "/summary.json"));
  EXPECT_NE(summary["message"].get<std::string>().find("interrupted"), std::string::npos) << summary.dump(2);
  EXPECT_TRUE(testing::find_processes({"--deployment", "--out", dir}).empty());
}

TEST(Distributed, SigtermToTheLauncherStopsEveryProcess) {
  const std::string file = testing::repo_deployment_path("paper-distributed.yaml");
  const std::string dir = testing::make_temp_dir("sigterm");
  const pid_t launcher = testing::start_process(
      {SBW_BINARY, "launch", file, "--out", dir, "--domain-id", "25", "--quiet"}, dir + "/launch.log");
  testing::wait_for_file(dir + "/recording.csv", 100'000, 60);
  nlohmann::json summary;
  ASSERT_NO_FATAL_FAILURE(stop_with_sigterm(launcher, dir, summary));
  EXPECT_TRUE(testing::dds_shm_port_files(25).empty());
  const auto rec = testing::read_recording(dir + "/recording.csv");
  EXPECT_GT(rec.rows.size(), 0u);
  std::filesystem::remove_all(dir);
}

// Waits until the launch writing into `dir` has recorded more than `bytes`.
void wait_for_recording(const std::string& dir, std::uintmax_t bytes) {
  testing::wait_for_file(dir + "/recording.csv", bytes, 60);
}

// A launch of paper-distributed.yaml on `domain`, started and well under way.
struct RunningLaunch {
  pid_t pid;
  std::string dir;
};
RunningLaunch start_launch(const std::string& tag, int domain, const std::vector<std::string>& extra = {}) {
  const std::string dir = testing::make_temp_dir(tag);
  std::vector<std::string> argv = {SBW_BINARY,
                                   "launch",
                                   testing::repo_deployment_path("paper-distributed.yaml"),
                                   "--out",
                                   dir,
                                   "--domain-id",
                                   std::to_string(domain),
                                   "--quiet"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  const pid_t pid = testing::start_process(argv, dir + "/launch.log");
  wait_for_recording(dir, 100'000);
  return {pid, dir};
}

// Stopped with the recorder off the network: the processes finish their
// logs, and the recorder then records exactly the steps every one of them completed.
TEST(Distributed, SigtermToTheLauncherStillRecordsTheStepsThatRanWhenTheRecorderRunsAfterTheRun) {
  const std::string file = testing::repo_deployment_path("paper-distributed.yaml");
  const std::string dir = testing::make_temp_dir("sigterm_after_run");
  const pid_t launcher =
      testing::start_process({SBW_BINARY, "launch", file, "--out", dir, "--domain-id", "18", "--quiet", "--set",
                              "dds.observers=after_run", "--set", "dds.implementation=cyclonedds"},
                             dir + "/launch.log");
  testing::wait_for_file(dir + "/processes/plant.outputs.mcap", 300'000, 60);
  nlohmann::json summary;
  ASSERT_NO_FATAL_FAILURE(stop_with_sigterm(launcher, dir, summary));
  const auto rec = testing::read_recording(dir + "/recording.csv");
  EXPECT_GT(rec.rows.size(), 1000u);
  EXPECT_EQ(static_cast<int64_t>(rec.rows.size()), summary["steps_completed"].get<int64_t>()) << summary.dump(2);
  EXPECT_LT(summary["steps_completed"].get<int64_t>(), 30000);
  std::filesystem::remove_all(dir);
}

TEST(Distributed, AKilledLauncherLeavesNoProcessBehind) {
  const auto [launcher, dir] = start_launch("kill9_launcher", 29);
  ASSERT_FALSE(testing::find_processes({"--deployment", "--out", dir}).empty()) << "the run is not running";
  ASSERT_EQ(kill(launcher, SIGKILL), 0);
  testing::wait_process(launcher, 10);
  // Its children get SIGTERM from the kernel (PR_SET_PDEATHSIG) and stop at the next step.
  // (Waited for up to 60 s: at the next step by construction, however slow the host.)
  const auto until = Clock::now() + std::chrono::seconds(60);
  while (Clock::now() < until && !testing::find_processes({"--deployment", "--out", dir}).empty())
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_TRUE(testing::find_processes({"--deployment", "--out", dir}).empty())
      << "processes of the killed launch still run 60 s later";
  EXPECT_TRUE(std::filesystem::exists(dir + "/RUNNING")) << "a killed launch leaves its marker";
  std::filesystem::remove_all(dir);
}

TEST(Distributed, ASecondLaunchOnTheSameDomainIsRefusedAndTheFirstIsUndisturbed) {
  const auto [first, dir] = start_launch("domain_in_use", 30);
  Launch second = launch(testing::repo_deployment_path("paper-distributed.yaml"), 30, {"--duration", "1"});
  EXPECT_TRUE(WIFEXITED(second.status) && WEXITSTATUS(second.status) == 2) << second.log;
  EXPECT_NE(second.log.find("DDS domain 30 is in use on this host by sbw launch pid " + std::to_string(first) +
                            " into " + dir),
            std::string::npos)
      << second.log;
  EXPECT_FALSE(std::filesystem::exists(second.dir + "/recording.csv")) << "the refused launch ran something";
  ASSERT_EQ(kill(first, SIGTERM), 0);
  const int status = testing::wait_process(first, 30);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 4);  // interrupted, by us
  const auto summary = nlohmann::json::parse(testing::read_file(dir + "/summary.json"));
  EXPECT_NE(summary["message"].get<std::string>().find("interrupted"), std::string::npos) << summary.dump(2);
  for (const auto& p : summary["processes"]) EXPECT_EQ(p["rejected_samples"], 0) << p.dump();
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(second.dir);
}

// A peer that stalls (SIGSTOP, a swapped-out VM) for less than the input
// timeout is late, not lost: the run waits for it and gives the same bits.
TEST(Distributed, AStallShorterThanTheInputTimeoutCompletesWithTheSameBits) {
  const auto [launcher, dir] = start_launch("stall", 32, {"--duration", "8"});
  const std::vector<pid_t> sensor = testing::find_processes({"process", "sensor", "--out", dir});
  ASSERT_EQ(sensor.size(), 1u);
  const auto stopped = Clock::now();
  ASSERT_EQ(kill(sensor[0], SIGSTOP), 0);
  std::this_thread::sleep_for(std::chrono::seconds(3));  // input_timeout is 5 s, the lease too (0: input_timeout)
  ASSERT_EQ(kill(sensor[0], SIGCONT), 0);
  const double stalled_s = std::chrono::duration<double>(Clock::now() - stopped).count();
  const int status = testing::wait_process(launcher, 120);
  if (stalled_s > 4.5) {
    std::filesystem::remove_all(dir);
    GTEST_SKIP() << "this test's process was held up: the sensor was stopped " << stalled_s
                 << " s, not 3, too close to the 5 s input timeout";
  }
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << testing::read_file(dir + "/launch.log");
  EXPECT_TRUE(testing::read_file(dir + "/recording.csv") == one_process_recording("paper-distributed.yaml", 8.0))
      << "recordings differ";
  std::filesystem::remove_all(dir);
}

// A stall longer than the input timeout fails the run - and the one named is
// the stalled process, not the first of its peers to time out: they all
// report it at once; it finds its peers gone only when it runs again, later.
TEST(Distributed, AStallLongerThanTheInputTimeoutIsBlamedOnTheStalledProcess) {
  const auto [launcher, dir] = start_launch("long_stall", 45, {"--duration", "20", "--set", "dds.input_timeout=1.5"});
  const std::vector<pid_t> sensor = testing::find_processes({"process", "sensor", "--out", dir});
  ASSERT_EQ(sensor.size(), 1u);
  ASSERT_EQ(kill(sensor[0], SIGSTOP), 0);
  std::this_thread::sleep_for(std::chrono::seconds(4));
  ASSERT_EQ(kill(sensor[0], SIGCONT), 0);
  const int status = testing::wait_process(launcher, 120);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 4) << testing::read_file(dir + "/launch.log");
  const auto summary = nlohmann::json::parse(testing::read_file(dir + "/summary.json"));
  EXPECT_EQ(summary["stopped_by"], "sensor") << summary["message"];
  EXPECT_NE(summary["message"].get<std::string>().find("stalled or was unreachable"), std::string::npos)
      << summary["message"];
  std::filesystem::remove_all(dir);
}

// dds.data_sharing: Fast DDS's shared-memory data-sharing is in use (its
// segments exist while the run goes) and the bits stay those of one process.
TEST(Distributed, DataSharingIsInUseWhenConfiguredAndGivesTheSameBits) {
  auto segments = [] {
    int n = 0;
    for (const auto& e : std::filesystem::directory_iterator("/dev/shm"))
      n += e.path().filename().string().rfind("fast_datasharing", 0) == 0 ? 1 : 0;
    return n;
  };
  const int before = segments();
  const auto [launcher, dir] = start_launch("data_sharing", 54, {"--duration", "10", "--set", "dds.data_sharing=true"});
  const int during = segments();
  // Lockstep uses Fast DDS's shared-memory transport (real time does not:
  // Realtime.DistributedRunAppliesTheFailSafe...).
  EXPECT_FALSE(testing::dds_shm_port_files(54).empty()) << "no shared-memory port in lockstep";
  const int status = testing::wait_process(launcher, 120);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << testing::read_file(dir + "/launch.log");
  EXPECT_GT(during, before) << "no data-sharing segment in /dev/shm during the run";
  EXPECT_TRUE(testing::read_file(dir + "/recording.csv") == one_process_recording("paper-distributed.yaml", 10.0))
      << "recordings differ";
  std::filesystem::remove_all(dir);
}

// dds.step_on_receive (default): the thread that received the sample a loop
// waits for runs the step (dds/loop_fiber.h). Each process reports who
// resumed its loop; off, the loop thread does everything. Same bits both ways.
TEST(Distributed, StepsRunOnTheReceiveThreadAndEitherWayGiveTheBitsOfOneProcess) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "loop fibers are off under ASan/TSan (dds/loop_fiber.h)";
#endif
  const std::string local = one_process_recording("paper-distributed.yaml", 10.0);
  for (const auto& [implementation, domain] : {std::pair{"cyclonedds", 56}, std::pair{"fastdds", 57}}) {
    Launch on = launch(testing::repo_deployment_path("paper-hil.yaml"), domain,
                       {"--duration", "10", "--set", std::string("dds.implementation=") + implementation});
    ASSERT_TRUE(WIFEXITED(on.status) && WEXITSTATUS(on.status) == 0) << implementation << "\n" << on.log;
    for (const auto& p : on.summary["processes"]) {
      ASSERT_TRUE(p.contains("loop_resumes")) << p.dump();
      const int64_t received = p["loop_resumes"]["on_receive_thread"], loop = p["loop_resumes"]["on_loop_thread"];
      // A step whose samples all came while the loop still ran resumes
      // nothing, so the count is not one a step; but receive threads ran steps.
      EXPECT_GT(received, 0) << implementation << ": no step ran on a receive thread: " << p.dump();
      // The loop thread only starts the loop and resumes it when a wait
      // times out, after 50 ms at least (dds_transport.cc, wait_until): at
      // most once per 50 ms of the run - the steps ran on the receive threads.
      EXPECT_LE(loop, 2 + p["run_seconds"].get<double>() / 0.05)
          << implementation << ": the loop thread should only start the loop and time out";
    }
    EXPECT_TRUE(testing::read_file(on.dir + "/recording.csv") == local) << implementation << ": recordings differ";
    std::filesystem::remove_all(on.dir);

    Launch off = launch(testing::repo_deployment_path("paper-hil.yaml"), domain,
                        {"--duration", "10", "--set", std::string("dds.implementation=") + implementation, "--set",
                         "dds.step_on_receive=false"});
    ASSERT_TRUE(WIFEXITED(off.status) && WEXITSTATUS(off.status) == 0) << implementation << "\n" << off.log;
    for (const auto& p : off.summary["processes"]) EXPECT_FALSE(p.contains("loop_resumes")) << p.dump();
    EXPECT_TRUE(testing::read_file(off.dir + "/recording.csv") == local) << implementation << ": recordings differ";
    std::filesystem::remove_all(off.dir);
  }
}

// With dds.step_on_receive a step - and its writes - runs on the receive
// thread, the thread that also processes the readers' acknowledgments. A
// Cyclone DDS writer blocks once its unacknowledged bytes pass its high-water
// mark, and then waits for acknowledgments only it could have processed:
// with Cyclone's default marks (30 kB growing to 500 kB) 3 of 30 ping-pongs
// beside a CPU-heavy run stalled for the input timeout and failed.
// Busy threads here (three per CPU) take the CPUs from the ping-pong's
// processes, so that acknowledgments are late; no write may block, and every
// run completes. With Cyclone's default marks this test failed 3 of 6 times,
// with ours (dds/cyclonedds_middleware.cc: 512 kB) 0 of 10.
TEST(Distributed, WritesOnTheReceiveThreadNeverWaitForAcknowledgmentsUnderLoad) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "loop fibers are off under ASan/TSan (dds/loop_fiber.h)";
#endif
  std::atomic<bool> busy{true};
  std::vector<std::thread> spinners;
  for (unsigned i = 0; i < 3 * std::max(1u, std::thread::hardware_concurrency()); ++i)
    spinners.emplace_back([&busy] {
      volatile uint64_t n = 0;
      while (busy.load(std::memory_order_relaxed)) n = n + 1;
    });
  // Cyclone DDS three times (it counts blocked writes); Fast DDS, whose
  // writers block only on a full history of 4,096 samples, once.
  for (const char* implementation : {"cyclonedds", "cyclonedds", "cyclonedds", "fastdds"}) {
    Launch l = launch(testing::repo_deployment_path("pingpong-dds.yaml"), 15,
                      {"--duration", "20", "--set", std::string("dds.implementation=") + implementation});
    EXPECT_TRUE(WIFEXITED(l.status) && WEXITSTATUS(l.status) == 0) << implementation << "\n" << l.log;
    ASSERT_EQ(l.summary["processes"].size(), 2u) << l.log;
    for (const auto& p : l.summary["processes"]) {
      // A step waits for the other relay's sample unless it came while the
      // loop still ran (then no resume): the receive threads must have run
      // steps, else no write below came from one. The loop thread resumes
      // the loop only after a 50 ms wait (as above).
      const int64_t received = p["loop_resumes"]["on_receive_thread"], loop = p["loop_resumes"]["on_loop_thread"];
      EXPECT_GT(received, 0) << "no step ran on a receive thread: " << p.dump();
      EXPECT_LE(loop, 2 + p["run_seconds"].get<double>() / 0.05) << "the steps ran on the receive thread: " << p.dump();
      if (std::string(implementation) == "fastdds") {
        EXPECT_FALSE(p.contains("writes_throttled")) << "Fast DDS does not count them: " << p.dump();
        continue;
      }
      ASSERT_TRUE(p.contains("writes_throttled")) << p.dump();
      EXPECT_EQ(p["writes_throttled"]["writes"], 0) << p.dump();
    }
    std::filesystem::remove_all(l.dir);
  }
  busy = false;
  for (std::thread& t : spinners) t.join();
}

// dds.observers: after_run. The processes no other process reads from (the
// recorder's) are planned off the network: nobody's peer or reader; their
// producers log what they read instead.
TEST(Distributed, AfterRunProcessesAreThoseNoOtherProcessReadsFromAndTheirProducersLogForThem) {
  const Deployment d = load_deployment(testing::repo_deployment_path("paper-distributed.yaml"), builtin_components(),
                                       {Override("dds.observers", "after_run")});
  EXPECT_EQ(after_run_processes(d, map_topics(d, builtin_components())), std::set<std::string>{"recorder"});
  const ProcessAssignment recorder = plan_process(d, builtin_components(), "recorder");
  EXPECT_TRUE(recorder.after_run);
  EXPECT_TRUE(recorder.logged.empty());
  const ProcessAssignment plant = plan_process(d, builtin_components(), "plant");
  EXPECT_FALSE(plant.after_run);
  EXPECT_EQ(plant.logged, std::vector<std::string>{"plant_state"});
  for (const ProcessPeer& p : plant.plan.peers) EXPECT_NE(p.process, "recorder");
  for (const TopicRoute& r : plant.plan.routes)
    for (const std::string& reader : r.remote_readers) EXPECT_NE(reader, "recorder") << r.topic;
  const ProcessAssignment controller = plan_process(d, builtin_components(), "controller");
  // The command goes to the fault injector on DDS, and into the log for the recorder.
  EXPECT_EQ(controller.logged.size(), 3u);  // command, diagnostics, fuzzy weights
  for (const TopicRoute& r : controller.plan.routes)
    if (r.topic == "command") {
      EXPECT_EQ(r.remote_readers, std::vector<std::string>{"fault_injector"});
    }

  const Deployment hil = load_deployment(testing::repo_deployment_path("paper-hil.yaml"), builtin_components(),
                                         {Override("dds.observers", "after_run")});
  EXPECT_EQ(after_run_processes(hil, map_topics(hil, builtin_components())), std::set<std::string>{"logger"});
  const Deployment live = load_deployment(testing::repo_deployment_path("paper-hil.yaml"), builtin_components());
  EXPECT_TRUE(after_run_processes(live, map_topics(live, builtin_components())).empty());
}

// Participant ids (launch/process_planner.h participant_ids): the processes no
// other process reads from (the recorder's) take the last ids, so that a
// writer's sends to the readers the loop waits for go out before the
// recorder's; the others keep the deployment's order. Every process's plan
// and its peers' agree on them.
TEST(Distributed, ProcessesNoOtherProcessReadsFromTakeTheLastParticipantIds) {
  const Deployment d = load_deployment(testing::repo_deployment_path("paper-distributed.yaml"), builtin_components());
  ASSERT_EQ(d.processes().front(), "recorder") << "listed first in the deployment";
  const std::map<std::string, int> ids = participant_ids(d, map_topics(d, builtin_components()));
  const int n = static_cast<int>(d.processes().size());
  EXPECT_EQ(ids.at("recorder"), n - 1);
  int expected = 0;
  for (const std::string& p : d.processes()) {
    if (p != "recorder") {
      EXPECT_EQ(ids.at(p), expected++) << p;
    }
  }
  for (const std::string& p : d.processes()) {
    const ProcessAssignment a = plan_process(d, builtin_components(), p);
    EXPECT_EQ(a.plan.index, ids.at(p)) << p;
    for (const ProcessPeer& peer : a.plan.peers)
      EXPECT_EQ(peer.index, ids.at(peer.process)) << p << " -> " << peer.process;
  }
  const Deployment hil = load_deployment(testing::repo_deployment_path("paper-hil.yaml"), builtin_components());
  const std::map<std::string, int> hil_ids = participant_ids(hil, map_topics(hil, builtin_components()));
  EXPECT_EQ(hil_ids.at("logger"), static_cast<int>(hil.processes().size()) - 1);
}

// Lockstep's lookahead (launch/lookahead_gates.h): a process waits for a peer's
// progress only if that peer reads its topics and no path of topics from the
// peer back to it holds it within `lookahead` steps. In the paper's loop every
// process but the reference is held by its inputs (the plant's actuation is
// one delayed edge behind the chain); the recorder reads everything and is
// read by no one, so everyone waits for it while it is on the network. Only
// the processes someone waits for report progress. With the smallest
// lookahead the run still gives the bits of one process.
TEST(Distributed, OnlyProcessesTheirInputsDoNotHoldBackWaitForPeerProgressAndTheBitsStay) {
  auto plans = [](const Overrides& o) {
    const Deployment d =
        load_deployment(testing::repo_deployment_path("paper-distributed.yaml"), builtin_components(), o);
    std::map<std::string, ProcessPlan> out;
    for (const std::string& p : d.processes()) out[p] = plan_process(d, builtin_components(), p).plan;
    return out;
  };
  auto sorted = [](std::vector<std::string> v) {
    std::sort(v.begin(), v.end());
    return v;
  };
  const auto after_run = plans({Override("dds.observers", "after_run")});
  EXPECT_EQ(after_run.at("reference").lookahead_peers, std::vector<std::string>{"controller"});
  for (const char* p : {"plant", "sensor", "observer", "controller", "fault_injector"})
    EXPECT_TRUE(after_run.at(p).lookahead_peers.empty()) << p;
  for (const auto& [name, plan] : after_run)
    if (name != "recorder") {
      EXPECT_EQ(plan.reports_progress, name == "controller") << name;
    }

  const auto live = plans({});
  EXPECT_EQ(sorted(live.at("reference").lookahead_peers), (std::vector<std::string>{"controller", "recorder"}));
  for (const char* p : {"plant", "sensor", "observer", "controller", "fault_injector"})
    EXPECT_EQ(live.at(p).lookahead_peers, std::vector<std::string>{"recorder"}) << p;
  EXPECT_TRUE(live.at("recorder").lookahead_peers.empty());
  for (const auto& [name, plan] : live)
    EXPECT_EQ(plan.reports_progress, name == "controller" || name == "recorder") << name;

  // A lookahead of 1: the reference may lead the controller by one step only.
  const std::string local = one_process_recording("paper-distributed.yaml", 5.0);
  Launch l = launch(testing::repo_deployment_path("paper-distributed.yaml"), 66,
                    {"--duration", "5", "--set", "dds.implementation=cyclonedds", "--set", "dds.observers=after_run",
                     "--set", "dds.lookahead=1"});
  ASSERT_TRUE(WIFEXITED(l.status) && WEXITSTATUS(l.status) == 0) << l.log;
  EXPECT_TRUE(testing::read_file(l.dir + "/recording.csv") == local) << "recordings differ";
  std::filesystem::remove_all(l.dir);
}

// After the run, on the logs: the recording of a lockstep run is the bits of
// one process, with the recorder's process never on DDS, for seven processes
// on Cyclone DDS and three on Fast DDS. The logs go once the recording has them.
TEST(Distributed, ObserversRunAfterTheRunGiveTheBitsOfOneProcess) {
  const std::string local = one_process_recording("paper-distributed.yaml", 10.0);
  struct Case {
    const char* deployment;
    const char* implementation;
    const char* observer;
    int domain;
  };
  for (const Case& c : {Case{"paper-distributed.yaml", "cyclonedds", "recorder", 58},
                        Case{"paper-hil.yaml", "fastdds", "logger", 59}}) {
    Launch l = launch(testing::repo_deployment_path(c.deployment), c.domain,
                      {"--duration", "10", "--set", std::string("dds.implementation=") + c.implementation, "--set",
                       "dds.observers=after_run"});
    ASSERT_TRUE(WIFEXITED(l.status) && WEXITSTATUS(l.status) == 0) << c.deployment << "\n" << l.log;
    EXPECT_EQ(l.summary["outcome"], "completed");
    EXPECT_EQ(l.summary["steps_completed"], 10000);
    EXPECT_EQ(l.summary["rows_recorded"], 10000);
    int after_run = 0;
    for (const auto& p : l.summary["processes"]) {
      if (p["process"] == c.observer) {
        ++after_run;
        EXPECT_EQ(p.value("after_run", false), true) << p.dump();
        EXPECT_FALSE(p.contains("dds_implementation")) << "not on DDS: " << p.dump();
      } else {
        EXPECT_FALSE(p.contains("after_run")) << p.dump();
        EXPECT_EQ(p["dds_implementation"], c.implementation) << p.dump();
      }
    }
    EXPECT_EQ(after_run, 1);
    EXPECT_TRUE(testing::read_file(l.dir + "/recording.csv") == local) << c.deployment << ": recordings differ";
    for (const auto& e : std::filesystem::directory_iterator(l.dir + "/processes"))
      EXPECT_EQ(e.path().string().find(".outputs.mcap"), std::string::npos) << e.path() << " left behind";
    std::filesystem::remove_all(l.dir);
  }
}

// The live view is served by the recorder's process during the run, which
// after_run takes off the network: refused, saying what to set.
TEST(Distributed, ALiveViewOfARunWhoseRecorderRunsAfterTheRunIsRefusedWithTheSettingToChange) {
  Launch l = launch(testing::repo_deployment_path("paper-distributed.yaml"), 41,
                    {"--duration", "1", "--set", "dds.observers=after_run", "--live", "18790"}, 60);
  ASSERT_TRUE(WIFEXITED(l.status)) << l.log;
  EXPECT_EQ(WEXITSTATUS(l.status), 2) << l.log;
  EXPECT_NE(l.log.find("runs after the run (dds.observers: after_run)"), std::string::npos) << l.log;
  EXPECT_NE(l.log.find("set dds.observers=live"), std::string::npos) << l.log;
  std::filesystem::remove_all(l.dir);
}

}  // namespace
}  // namespace sbw
