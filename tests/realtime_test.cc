// Real-time mode: paced steps, per-component statistics, fail-safe on a dead
// peer. The tests check that the statistics are present and consistent, not
// timing thresholds (the machine is shared).
#include <dirent.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <vector>

#include "test_support/deployments.h"
#include "test_support/processes.h"

namespace sbw {
namespace {

using Clock = std::chrono::steady_clock;

// A test's run directory is removed when the test passed; a failed test keeps
// it (launch log, processes' records) and says where: the failure can then be
// read after the fact, also in CI.
void remove_unless_failed(const std::string& dir) {
  if (::testing::Test::HasFailure()) {
    std::fprintf(stderr, "kept the failed test's directory: %s\n", dir.c_str());
    return;
  }
  std::filesystem::remove_all(dir);
}

void expect_consistent_timing(const nlohmann::json& rt, const std::string& component, int64_t steps) {
  ASSERT_TRUE(rt.contains(component)) << component;
  const auto& c = rt[component];
  EXPECT_EQ(c["steps"], steps) << component;
  for (const char* counter : {"deadline_misses", "overruns", "stale_input_steps"}) {
    EXPECT_GE(c[counter].get<int64_t>(), 0) << component << " " << counter;
    EXPECT_LE(c[counter].get<int64_t>(), steps) << component << " " << counter;
  }
  for (const char* stat : {"compute_us", "input_age_us"}) {
    const double p50 = c[stat]["p50"], p99 = c[stat]["p99"], max = c[stat]["max"];
    EXPECT_GE(p50, 0.0) << component << " " << stat;
    EXPECT_LE(p50, p99) << component << " " << stat;
    EXPECT_LE(p99, max) << component << " " << stat;
  }
}

// One row of a miss log (misses.csv: component, kind, first_step, steps,
// first_release_ns): a run of steps of one kind, or a component's steps.
struct MissRun {
  std::string component, kind;
  int64_t first = -1, steps = -1, release = -1;
};
// Every row of a miss log; its header and each row are checked (a failure).
std::vector<MissRun> read_miss_log(const std::string& path) {
  std::istringstream log(testing::read_file(path));
  std::string line;
  std::getline(log, line);
  EXPECT_EQ(line, "component,kind,first_step,steps,first_release_ns") << path;
  std::vector<MissRun> rows;
  while (std::getline(log, line)) {
    char component[64] = {}, kind[32] = {};
    long long first = -1, steps = -1, release = -1;
    if (std::sscanf(line.c_str(), "%63[^,],%31[^,],%lld,%lld,%lld", component, kind, &first, &steps, &release) != 5) {
      ADD_FAILURE() << path << ": not a miss-log row: " << line;
      continue;
    }
    rows.push_back({component, kind, first, steps, release});
  }
  return rows;
}

// The longest run of consecutive steps of one kind (overrun, deadline_miss) of `component`.
int64_t longest_run(const std::vector<MissRun>& log, const std::string& component, const std::string& kind) {
  int64_t longest = 0;
  for (const MissRun& r : log)
    if (r.component == component && r.kind == kind) longest = std::max(longest, r.steps);
  return longest;
}

// The release of step 0 of every component in a real-time launch into
// `out`, from its processes' miss logs (run/miss_log.h).
std::map<std::string, int64_t> step0_releases(const std::string& out, const std::vector<std::string>& processes) {
  std::map<std::string, int64_t> release;
  for (const std::string& p : processes)
    for (const MissRun& r : read_miss_log(out + "/processes/" + p + ".misses.csv"))
      if (r.kind == "steps") release[r.component] = r.release;
  return release;
}

// Where a test needs the loop to have kept real time except where the test
// itself held it up: the share of the component steps outside steps
// [from, to) that missed a deadline or overran, from the miss logs of a
// launch into `out`. This machine's DAMON alone costs about 1 % (a few
// steps every 512 ms, docs/distributed.md, "Deadline misses"); a host too busy or too stalled for
// a 1 kHz loop costs far more, and such a test then skips, saying how much
// (the reason is measured). "" if the share was at most `max_share`.
std::string host_did_not_keep_real_time(const std::string& out, int64_t from, int64_t to, double max_share) {
  int64_t outside = 0, steps_outside = 0;
  std::map<std::string, int64_t> by_component;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(out + "/processes", ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() < 11 || name.compare(name.size() - 11, 11, ".misses.csv") != 0) continue;
    for (const MissRun& r : read_miss_log(e.path().string())) {
      const int64_t inside = std::max<int64_t>(0, std::min(r.first + r.steps, to) - std::max(r.first, from));
      if (r.kind == "steps") steps_outside += r.steps - inside;
      if (r.kind != "deadline_miss" && r.kind != "overrun") continue;
      outside += r.steps - inside;
      by_component[r.component] += r.steps - inside;
    }
  }
  const double share = static_cast<double>(outside) / static_cast<double>(std::max<int64_t>(1, steps_outside));
  if (steps_outside > 0 && share <= max_share) return "";
  std::string detail;
  for (const auto& [c, n] : by_component)
    if (n > 0) detail += (detail.empty() ? "" : ", ") + c + " " + std::to_string(n);
  return fmt::format(
      "the host did not keep the loop in real time: {} deadline misses and overruns in {} component steps ({:.2f} "
      "per 100; a step can have both) outside steps [{}, {}) ({}; at most {:.1f} per 100 for this test)",
      outside, steps_outside, 100.0 * share, from, to, detail.empty() ? "no miss log" : detail, 100.0 * max_share);
}

TEST(Realtime, OneProcessRunIsPacedAndReportsConsistentStatistics) {
  const Deployment d = testing::load_repo_deployment("paper.yaml", {{"mode", "realtime"}, set_duration(1.0)});
  const std::string dir = testing::make_temp_dir("rt_one");
  const RunReport r = run_deployment(d, builtin_components(), RunOptions{dir, {}});
  ASSERT_TRUE(r.outcome.completed()) << r.outcome.message;
  EXPECT_GE(r.wall_seconds, 1.0) << "1 s simulated at 1 kHz takes at least 1 s of wall time";
  const auto summary = nlohmann::json::parse(testing::read_file(dir + "/summary.json"));
  EXPECT_EQ(summary["mode"], "realtime");
  for (const char* c : {"reference", "plant", "sensor", "observer", "controller", "fault_injector", "recorder"})
    expect_consistent_timing(summary["realtime"], c, 1000);
  const auto& lat = summary["end_to_end_latency_us"];
  EXPECT_GT(lat["count"].get<int64_t>(), 0);
  EXPECT_LE(lat["count"].get<int64_t>(), 1000);
  EXPECT_LE(lat["p50"].get<double>(), lat["p99"].get<double>());
  EXPECT_LE(lat["p99"].get<double>(), lat["max"].get<double>());
  EXPECT_NE(testing::read_file(dir + "/timing.csv").find("\nplant,compute,"), std::string::npos)
      << "sbw run writes its timing distributions too";
  // In one process every same-step input is there in time: the recording is
  // the lockstep one, whatever the timing.
  const std::string lockstep_dir = testing::make_temp_dir("rt_lockstep");
  run_deployment(testing::load_repo_deployment("paper.yaml", {set_duration(1.0)}), builtin_components(),
                 RunOptions{lockstep_dir, {}});
  EXPECT_TRUE(testing::read_file(dir + "/recording.csv") == testing::read_file(lockstep_dir + "/recording.csv"));
  remove_unless_failed(dir);
  remove_unless_failed(lockstep_dir);
}

// Timing faults act in real time: the overruns and skipped steps they inject
// appear in the statistics, counted.
TEST(Realtime, TimingFaultsProduceTheOverrunsAndSkippedStepsTheyInject) {
  const Deployment d = testing::load_repo_deployment(
      "paper.yaml",
      {{"mode", "realtime"},
       set_duration(1.0),
       {"faults.slow",
        "{kind: timing.overrun, target: controller, schedule: {once: {start: 0.3, duration: 0.1}}, "
        "params: {extra: 0.0015}}"},
       {"faults.gap", "{kind: timing.skip, target: sensor, schedule: {once: {start: 0.6, duration: 0.05}}}"}});
  const std::string dir = testing::make_temp_dir("rt_timing_faults");
  const RunReport r = run_deployment(d, builtin_components(), RunOptions{dir, {}, nullptr});
  ASSERT_TRUE(r.outcome.completed()) << r.outcome.message;
  const auto summary = nlohmann::json::parse(testing::read_file(dir + "/summary.json"));
  const auto& controller = summary["realtime"]["controller"];
  EXPECT_EQ(controller["fault_delayed_steps"], 100) << "0.1 s at 1 kHz";
  // Each of those steps computes for at least 1.5 ms, past its 1 ms deadline.
  EXPECT_GE(controller["overruns"].get<int64_t>(), 100);
  EXPECT_GE(controller["compute_us"]["max"].get<double>(), 1500.0);
  EXPECT_EQ(summary["realtime"]["sensor"]["skipped_steps"], 50);
  EXPECT_EQ(summary["realtime"]["plant"]["skipped_steps"], 0);
  EXPECT_EQ(summary["faults"]["slow"]["active_steps"], 100);
  // The miss log (misses.csv) says which steps: the injected ones, 300-399,
  // among the controller's overruns, which add up to its count.
  int64_t overran = 0;
  bool injected_listed = false;
  for (const MissRun& r : read_miss_log(dir + "/misses.csv")) {
    if (r.component != "controller" || r.kind != "overrun") continue;
    overran += r.steps;
    injected_listed |= r.first <= 300 && r.first + r.steps >= 400;
  }
  EXPECT_EQ(overran, controller["overruns"].get<int64_t>());
  EXPECT_TRUE(injected_listed) << testing::read_file(dir + "/misses.csv");
  remove_unless_failed(dir);
}

// paper.yaml for 10 s in real time in one process, with these overrides: its summary.json.
nlohmann::json paper_realtime_summary(const std::string& tag, Overrides overrides) {
  overrides.insert(overrides.begin(), {{"mode", "realtime"}, set_duration(10.0)});
  testing::FinishedRun run = testing::run_to_files("paper.yaml", tag, overrides);
  remove_unless_failed(run.dir);
  return run.summary;
}

// A late sensor in real time (docs/faults.md, "Missed samples"): bursts of
// skipped sensor steps leave the observer and the controller the measurement
// they had. Predicted (missed_inputs: predict, the default) the loop stays in
// its funnel; reused as if current, the same bursts throw it out (at 7.8 s
// here, run after run: the skip schedule is the seed's).
TEST(Realtime, BurstsOfSkippedSensorStepsThrowOutTheLoopThatReusesMissedMeasurementsNotTheOneThatPredictsThem) {
  auto run = [](const std::string& missed_inputs) {
    return paper_realtime_summary(
        "rt_held_" + missed_inputs,
        {{"faults.late_sensor",
          "{kind: timing.skip, target: sensor, schedule: {random: {rate: 10, mean_duration: 0.012, start: 1}}}"},
         {"components.observer.params.missed_inputs", missed_inputs},
         {"components.controller.params.missed_inputs", missed_inputs}});
  };
  const auto predicted = run("predict");
  EXPECT_EQ(predicted["verdict"], "held");
  EXPECT_EQ(predicted["steps_completed"], 10000);
  EXPECT_GT(predicted["realtime"]["sensor"]["skipped_steps"].get<int64_t>(), 500);
  const auto reused = run("reuse");
  EXPECT_EQ(reused["verdict"], "diverged") << "the bursts no longer break the loop that reuses: the test shows nothing";
}

// A sensor without the plant's state of its step (components/sensor/sensor.h,
// late_state): bursts of plant states lost on the way to the sensor, one
// process, real time. Skipping the step (the default), the sensor publishes
// nothing, and the observer and the controller predict the measurement they
// hold; measuring the state it has, it stamps an old value as new, which they
// use as current - the same bursts then throw the loop out (at 7.3 s here,
// run after run: the drop schedule is the seed's, and in one process every
// other input is in time).
TEST(Realtime, ASensorThatSkipsAStepWithoutItsStateKeepsTheFunnelThatOneMeasuringAnOldStateLoses) {
  auto run = [](const std::string& late_state) {
    return paper_realtime_summary("rt_late_state_" + late_state,
                                  {{"faults.lost_state",
                                    "{kind: communication.drop, target: plant_state, consumers: [sensor], "
                                    "schedule: {random: {rate: 10, mean_duration: 0.012, start: 1}}}"},
                                   {"components.sensor.params.late_state", late_state}});
  };
  const auto skipped = run("skip");
  EXPECT_EQ(skipped["verdict"], "held");
  EXPECT_EQ(skipped["steps_completed"], 10000);
  const auto& sensor = skipped["realtime"]["sensor"];
  // Every lost state is a skipped step, and nothing else is.
  EXPECT_EQ(sensor["stale_skipped_steps"], skipped["faults"]["lost_state"]["delivery_events"]);
  EXPECT_GT(sensor["stale_skipped_steps"].get<int64_t>(), 500);
  EXPECT_EQ(sensor["deadline_misses"], 0) << "a state a fault held is not a late one";
  EXPECT_EQ(skipped["realtime"]["plant"]["stale_skipped_steps"], 0);
  const auto measured = run("measure");
  EXPECT_EQ(measured["realtime"]["sensor"]["stale_skipped_steps"], 0);
  EXPECT_EQ(measured["verdict"], "diverged")
      << "the bursts no longer break the loop fed old states: the test shows nothing";
}

// On the 3-process split (paper-hil.yaml, robust enough at 1 kHz on 2 cores,
// see docs/benchmarks/distributed-experiments.md): the ECU process dies, the rig goes on.
// Waits (30 s at most) until the recorder has written rows (1024-row chunks
// of ~1 KB each): every process is then past its first inputs, whatever the load.
void wait_for_recording(const std::string& csv) { testing::wait_for_file(csv, 100'000, 30); }

// dds.observers: live (the recorder's process on the network) or after_run
// (it runs on the others' logs once they are done): either way the recording
// goes on to the end, holding the dead ECU's last samples. 8 s: past the dead
// ECU's lease (5 s after the kill); writers that kept every sample for it
// until then failed 4.1 s after the kill (middleware.h, kRealtimeDataHistory).
void expect_fail_safe_when_a_peer_dies(const std::string& observers, int domain,
                                       const std::string& implementation = "fastdds") {
  const std::string dir = testing::make_temp_dir("rt_kill");
  const pid_t launcher = testing::start_process(
      {SBW_BINARY, "launch", testing::repo_deployment_path("paper-hil.yaml"), "--out", dir + "/out", "--domain-id",
       std::to_string(domain), "--duration", "8", "--set", "mode=realtime", "--set", "dds.observers=" + observers,
       "--set", "dds.implementation=" + implementation, "--quiet"},
      dir + "/launch.log");
  // Kill the ECU (reference, observer, controller, fault injector) once it is running.
  if (observers == "live")
    wait_for_recording(dir + "/out/recording.csv");
  else
    testing::wait_for_file(dir + "/out/processes/ecu.outputs.mcap", 300'000, 30);  // ~0.3 s of its outputs
  // Real time does not use Fast DDS's shared memory (fastdds_middleware.cc): the
  // ECU killed while it held a lock in the rig's or the logger's port stalled
  // every sender to that port for 10 s (2 of 8 CI runs of this test).
  EXPECT_EQ(testing::dds_shm_port_files(domain), std::vector<std::string>{}) << "shared-memory ports in real time";
  // The ECU process, not the guard it forked for its log (recording/row_boundary_guard.h): the same command line.
  const std::vector<pid_t> ecu = testing::find_processes_not_forked({"process", "ecu", "--out", dir + "/out"});
  if (ecu.size() != 1u) kill(launcher, SIGTERM);
  ASSERT_EQ(ecu.size(), 1u) << "no ECU process to kill; launch log:\n" << testing::read_file(dir + "/launch.log");
  const Clock::time_point killed_at = Clock::now();
  ASSERT_EQ(kill(ecu[0], SIGKILL), 0);
  const int status = testing::wait_process(launcher, 60);
  const std::string log = testing::read_file(dir + "/launch.log");
  ASSERT_TRUE(WIFEXITED(status)) << log;
  EXPECT_EQ(WEXITSTATUS(status), 4) << "a process died: the run is reported failed\n" << log;
  const auto summary = nlohmann::json::parse(testing::read_file(dir + "/out/summary.json"));
  EXPECT_EQ(summary["stopped_by"], "ecu");
  nlohmann::json plant, logger;
  for (const auto& p : summary["processes"]) {
    if (p["process"] == "rig") plant = p;
    if (p["process"] == "logger") logger = p;
  }
  ASSERT_FALSE(plant.is_null());
  ASSERT_FALSE(logger.is_null());
  EXPECT_EQ(logger["outcome"], "completed") << logger.dump(2);
  EXPECT_EQ(logger.value("after_run", false), observers == "after_run") << logger.dump(2);
  // The plant never waits: it ran every step, on the fail-safe torque once its input went stale.
  EXPECT_EQ(plant["outcome"], "completed") << plant.dump(2);
  EXPECT_EQ(plant["steps_completed"], 8000);
  EXPECT_GT(plant["timing"]["plant"]["stale_input_steps"].get<int64_t>(), 0);
  const std::string stale = plant["timing"]["plant"]["first_stale_input"];
  EXPECT_NE(stale.find("input 'actuation' from 'fault_injector'"), std::string::npos) << stale;  // in the dead ECU
  EXPECT_NE(stale.find("using its fail-safe value"), std::string::npos) << stale;
  // The recording goes on to the end, with the fail-safe (zero) torque at the end.
  // The recorder holds the dead ECU's last samples, and records the plant's
  // fail-safe torque. (A component runs once all its inputs have delivered:
  // the first steps may be missing.)
  const auto rec = testing::read_recording(dir + "/out/recording.csv");
  ASSERT_GT(rec.rows.size(), 7000u);
  EXPECT_NEAR(rec.rows.back()[rec.column("t")], 7.999, 1e-9) << "recorded to the last step";
  EXPECT_EQ(rec.rows.back()[rec.column("tau_motor")], 0.0);
  EXPECT_LT(std::fabs(rec.rows.back()[rec.column("delta_f")]), 0.5) << "the unpowered rack stays bounded";
  expect_consistent_timing(summary["realtime"], "plant", 8000);
  // After the run, the logger's timing says nothing about the run: not reported.
  EXPECT_EQ(summary["realtime"].contains("recorder"), observers == "live");
  EXPECT_TRUE(testing::find_processes({"--deployment", "--out", dir + "/out"}).empty());
  // The plant never stood still: a blocked write held it 1.3 s (1,324 steps
  // overran in a row, Cyclone DDS) or 10 s (Fast DDS's shared memory). A
  // second in a row is far from both - on a host that kept the loop in real
  // time before the kill (after it every plant step misses its torque).
  const int64_t kill_step = (steady_ns(killed_at) - step0_releases(dir + "/out", {"rig"}).at("plant")) / 1'000'000;
  if (const std::string why = host_did_not_keep_real_time(dir + "/out", kill_step, 8000, 0.03); !why.empty()) {
    remove_unless_failed(dir);
    GTEST_SKIP() << why;
  }
  EXPECT_LT(longest_run(read_miss_log(dir + "/out/processes/rig.misses.csv"), "plant", "overrun"), 1000)
      << implementation;
  remove_unless_failed(dir);
}

TEST(Realtime, DistributedRunAppliesTheFailSafeWhenAPeerDiesAndKeepsRecording) {
  expect_fail_safe_when_a_peer_dies("live", 31);
}

TEST(Realtime, ObserversRunAfterTheRunRecordARealTimeRunToTheEndWhenAPeerDies) {
  expect_fail_safe_when_a_peer_dies("after_run", 40);
}

TEST(Realtime, ACycloneDdsRigAppliesTheFailSafeWhenAPeerDiesAndNeverWaitsForIt) {
  expect_fail_safe_when_a_peer_dies("live", 63, "cyclonedds");
}

// The kernel's view of one thread (/proc/PID/task/TID): policy, priority, CPUs.
struct ThreadView {
  int policy = -1;
  int priority = -1;
  std::vector<int> cpus;
};
ThreadView view_of(pid_t tid) {
  ThreadView v;
  v.policy = sched_getscheduler(tid);
  sched_param p{};
  if (sched_getparam(tid, &p) == 0) v.priority = p.sched_priority;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(tid, sizeof set, &set) == 0)
    for (int c = 0; c < CPU_SETSIZE; ++c)
      if (CPU_ISSET(c, &set)) v.cpus.push_back(c);
  return v;
}
std::vector<pid_t> threads_of(pid_t pid) {
  std::vector<pid_t> out;
  if (DIR* d = opendir(("/proc/" + std::to_string(pid) + "/task").c_str())) {
    while (dirent* e = readdir(d))
      if (e->d_name[0] != '.') out.push_back(static_cast<pid_t>(std::stol(e->d_name)));
    closedir(d);
  }
  return out;
}
// The threads of `pid` other than its main one: how many are SCHED_FIFO -
// each expected at `priority` on `cpus` - and how many at SCHED_OTHER.
struct ReceiveThreads {
  int fifo = 0, other = 0;
};
ReceiveThreads receive_threads_of(pid_t pid, int priority, const std::vector<int>& cpus) {
  ReceiveThreads n;
  for (pid_t tid : threads_of(pid)) {
    if (tid == pid) continue;
    const ThreadView t = view_of(tid);
    if (t.policy == SCHED_FIFO) {
      ++n.fifo;
      EXPECT_EQ(t.priority, priority) << "thread " << tid;
      EXPECT_EQ(t.cpus, cpus) << "thread " << tid;
    } else {
      ++n.other;
      EXPECT_EQ(t.policy, SCHED_OTHER) << "thread " << tid;
    }
  }
  return n;
}
int64_t locked_kb(pid_t pid) {  // VmLck of /proc/PID/status
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmLck:", 0) == 0) return std::stoll(line.substr(6));
  return -1;
}
pid_t parent_of(pid_t pid) {  // the PPid of /proc/PID/status
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("PPid:", 0) == 0) return static_cast<pid_t>(std::stol(line.substr(5)));
  return -1;
}
// The process of `process` in a launch into `out`, not its children with the
// same command line (a log's guard process, forked by it).
std::vector<pid_t> component_processes(const std::string& process, const std::string& out) {
  const std::vector<pid_t> all = testing::find_processes({"process", process, "--out", out});
  std::vector<pid_t> top;
  for (pid_t p : all)
    if (std::find(all.begin(), all.end(), parent_of(p)) == all.end()) top.push_back(p);
  return top;
}
bool holds_open(pid_t pid, const std::string& file) {  // a link in /proc/PID/fd points to `file`
  std::error_code ec;
  for (const auto& fd : std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec)) {
    std::error_code link_ec;
    if (std::filesystem::read_symlink(fd.path(), link_ec) == file) return true;
  }
  return false;
}
int32_t host_cpu_latency_us() {  // the PM QoS value in force: the smallest request on the host
  std::ifstream in("/dev/cpu_dma_latency", std::ios::binary);
  int32_t value = -1;
  in.read(reinterpret_cast<char*>(&value), sizeof value);
  return in ? value : -1;
}

// Scheduling from the deployment: the controller's process gets
// SCHED_FIFO 30 on CPU 1 with its memory locked - on the threads that run
// its steps only: the loop thread and, with dds.step_on_receive (the
// default), the receive threads that ran a step; its other DDS threads stay
// SCHED_OTHER (priorities designed, not inherited) - and a component without
// settings keeps the default. The controller's cpu_dma_latency_us: 0 is a
// PM QoS request its process holds open for the run (and reports), the
// observer's holds none. Both DDS implementations, and with the recorder
// after the run (each process logs its samples). Needs root (CI is).
// The threads on the loop's path get a component's realtime settings: the
// loop thread, the receive threads that run steps (the controller's), and
// those that only take in samples (the plant's: the torque its release
// reads; left at SCHED_OTHER, the VM agent held it ~0.9 ms while the
// plant's FIFO loop thread waited, docs/benchmarks/distributed-experiments.md). The other DDS
// threads keep the default.
TEST(Realtime, SchedulingSettingsAreAppliedToTheThreadsOnTheLoopsPathOnly) {
  if (geteuid() != 0) GTEST_SKIP() << "needs CAP_SYS_NICE and CAP_IPC_LOCK (root)";
  struct Case {
    const char* implementation;
    const char* domain;
    const char* observers;
  };
  for (const auto& [implementation, domain, observers] :
       {Case{"fastdds", "49", "live"}, Case{"cyclonedds", "13", "live"}, Case{"cyclonedds", "57", "after_run"}}) {
    // after_run: the processes log their own samples (a transport wrapped around the DDS one).
    SCOPED_TRACE(std::string(implementation) + ", observers " + observers);
    const std::string dir = testing::make_temp_dir("rt_sched");
    const pid_t launcher = testing::start_process(
        {SBW_BINARY,
         "launch",
         testing::repo_deployment_path("paper-distributed.yaml"),
         "--out",
         dir + "/out",
         "--domain-id",
         domain,
         "--duration",
         "6",
         "--set",
         "mode=realtime",
         "--set",
         std::string("dds.implementation=") + implementation,
         "--set",
         std::string("dds.observers=") + observers,
         "--set",
         "components.controller.realtime={priority: 30, cpus: [1], lock_memory: true, cpu_dma_latency_us: 0, "
         "required: true}",
         "--set",
         "components.plant.realtime={priority: 31, cpus: [0], required: true}",
         "--quiet"},
        dir + "/launch.log");
    // Running (after_run writes no recording until the end): a status file, then steps on the receive threads.
    testing::wait_for_file(dir + "/out/processes/controller.status", 1, 30);
    std::this_thread::sleep_for(std::chrono::seconds(2));
    const auto controller = component_processes("controller", dir + "/out");
    const auto observer = component_processes("observer", dir + "/out");
    ASSERT_EQ(controller.size(), 1u) << testing::read_file(dir + "/launch.log");
    ASSERT_EQ(observer.size(), 1u);
    const ThreadView loop = view_of(controller[0]);  // the main thread releases the steps
    EXPECT_EQ(loop.policy, SCHED_FIFO);
    EXPECT_EQ(loop.priority, 30);
    EXPECT_EQ(loop.cpus, std::vector<int>{1});
    EXPECT_GT(locked_kb(controller[0]), 1000) << "mlockall: the process's memory is locked";
    const ReceiveThreads controller_threads = receive_threads_of(controller[0], 30, {1});
    const int fifo_receive_threads = controller_threads.fifo;
    EXPECT_GE(fifo_receive_threads, 1) << "the receive thread that runs the steps (step_on_receive)";
    EXPECT_GT(controller_threads.other, 2) << "the DDS threads off the loop's path keep the default";
    EXPECT_EQ(view_of(observer[0]).policy, SCHED_OTHER) << "a component without settings keeps the default";
    // The plant's steps run on its loop thread at each release (its torque is
    // the previous step's: it waits for no sample); a receive thread brings it.
    const auto plant = component_processes("plant", dir + "/out");
    ASSERT_EQ(plant.size(), 1u);
    EXPECT_EQ(view_of(plant[0]).policy, SCHED_FIFO);
    const ReceiveThreads plant_threads = receive_threads_of(plant[0], 31, {0});
    const int plant_fifo_receive_threads = plant_threads.fifo;
    EXPECT_GE(plant_fifo_receive_threads, 1) << "the receive thread that takes in the torque";
    EXPECT_GT(plant_threads.other, 2) << "the plant's DDS threads off the loop's path keep the default";
    // The launcher's status line and host timeline yield to the loop, on a
    // thread of their own: the thread that starts the processes keeps the default.
    EXPECT_EQ(view_of(launcher).policy, SCHED_OTHER);
    int idle_threads = 0;
    for (pid_t tid : threads_of(launcher)) idle_threads += view_of(tid).policy == SCHED_IDLE ? 1 : 0;
    EXPECT_EQ(idle_threads, 1) << "the launcher's ticks run at SCHED_IDLE";
    EXPECT_EQ(locked_kb(observer[0]), 0);
    EXPECT_TRUE(holds_open(controller[0], "/dev/cpu_dma_latency")) << "the PM QoS request is held";
    EXPECT_FALSE(holds_open(observer[0], "/dev/cpu_dma_latency"));
    EXPECT_EQ(host_cpu_latency_us(), 0) << "the request in force on the host";
    const int status = testing::wait_process(launcher, 60);
    EXPECT_TRUE(WIFEXITED(status)) << testing::read_file(dir + "/launch.log");
    // The threads given the scheduling are the ones the process says ran its steps.
    const auto result = nlohmann::json::parse(testing::read_file(dir + "/out/processes/controller.json"));
    EXPECT_GE(result["loop_resumes"]["scheduled_receive_threads"].get<int>(), fifo_receive_threads)
        << result["loop_resumes"];
    EXPECT_GE(result["loop_resumes"]["scheduled_receive_threads"].get<int>(),
              result["loop_resumes"]["receive_threads"].get<int>())
        << "a thread that runs a step delivered its sample first";
    const auto plant_result = nlohmann::json::parse(testing::read_file(dir + "/out/processes/plant.json"));
    EXPECT_GE(plant_result["loop_resumes"]["scheduled_receive_threads"].get<int>(), plant_fifo_receive_threads)
        << plant_result["loop_resumes"];
    EXPECT_EQ(result.value("cpu_dma_latency_us", -1), 0);
    EXPECT_FALSE(
        nlohmann::json::parse(testing::read_file(dir + "/out/processes/observer.json")).contains("cpu_dma_latency_us"));
    remove_unless_failed(dir);
  }
}

// required: a setting the kernel refuses ends the process before step 0,
// naming it (CPU 1023 does not exist here).
TEST(Realtime, ARequiredSchedulingSettingThatIsRefusedIsAnErrorNamingIt) {
  const std::string dir = testing::make_temp_dir("rt_sched_refused");
  // A 1 s real-time paper run with the controller's realtime section set to
  // `section`; returns its exit status and fills `log`.
  auto run_with = [&dir](const std::string& name, const std::string& section, std::string& log) {
    const pid_t pid = testing::start_process(
        {SBW_BINARY, "run", testing::repo_deployment_path("paper.yaml"), "--out", dir + "/" + name, "--duration", "1",
         "--set", "mode=realtime", "--set", "components.controller.realtime=" + section},
        dir + "/" + name + ".log");
    const int status = testing::wait_process(pid, 60);
    log = testing::read_file(dir + "/" + name + ".log");
    return status;
  };
  std::string log;
  const int status = run_with("required", "{cpus: [1023], required: true}", log);
  ASSERT_TRUE(WIFEXITED(status)) << log;
  EXPECT_NE(WEXITSTATUS(status), 0) << log;
  EXPECT_NE(log.find("real-time scheduling refused: 'run': CPU affinity 1023: Invalid argument"), std::string::npos)
      << log;
  // Not required: a warning, and the run goes on.
  std::string log2;
  const int status2 = run_with("warned", "{cpus: [1023]}", log2);
  EXPECT_TRUE(WIFEXITED(status2) && WEXITSTATUS(status2) == 0) << log2;
  EXPECT_NE(log2.find("real-time scheduling not applied: 'run': CPU affinity 1023"), std::string::npos) << log2;
  remove_unless_failed(dir);
}

}  // namespace
}  // namespace sbw

namespace sbw {
namespace {

// The launcher's live status line (launch/live_status.h): during a real-time
// launch, every process keeps processes/<name>.status current and the
// launcher prints "[live] step k/N: deadline misses ..." (to a log: every
// 5 s). The last status of each process is its final result's. Each
// process also writes its timing distributions, and scripts/plot_timing.py
// draws them.
TEST(Realtime, ARealTimeLaunchShowsALiveStatusLineAndWritesItsTimingDistributions) {
  const std::string dir = testing::make_temp_dir("rt_status");
  const pid_t launcher = testing::start_process(
      {SBW_BINARY, "launch", testing::repo_deployment_path("paper-hil.yaml"), "--out", dir + "/out", "--domain-id",
       "53", "--duration", "12", "--set", "mode=realtime", "--set", "dds.implementation=cyclonedds"},
      dir + "/launch.log");
  const int status = testing::wait_process(launcher, 90);
  const std::string log = testing::read_file(dir + "/launch.log");
  ASSERT_TRUE(WIFEXITED(status)) << log;
  // The status lines: one every 5 s while the launcher's ticker gets a CPU
  // (it yields to everything, host/idle_ticker.h: on a busy host it may get
  // none), then always the final one, from each process's last status.
  std::vector<std::string> lines;
  for (std::size_t at = log.find("[live] step "); at != std::string::npos; at = log.find("[live] step ", at + 1))
    lines.push_back(log.substr(at, log.find('\n', at) - at));
  ASSERT_GE(lines.size(), 1u) << "no final status line:\n" << log;
  EXPECT_LE(lines.size(), 12u / 5 + 1) << log;
  std::vector<int64_t> steps;
  for (const std::string& l : lines) {
    steps.push_back(std::stoll(l.substr(12)));
    EXPECT_NE(l.find("/12000: deadline misses "), std::string::npos) << l;
  }
  EXPECT_TRUE(std::is_sorted(steps.begin(), steps.end())) << log;
  EXPECT_EQ(steps.back(), 12000) << "the final line: every process's last step\n" << log;
  for (std::size_t i = 0; i + 1 < lines.size(); ++i)
    EXPECT_NE(lines[i].find(", host CPU stolen "), std::string::npos) << "a line during the run: " << lines[i];
  const auto summary = nlohmann::json::parse(testing::read_file(dir + "/out/summary.json"));
  // This host's CPUs over the run (host/host_cpu.h): three shares of 100.
  // How the busy share compares with the processes' own CPU time depends on
  // the host's tick accounting and load: scripts/bench_host_figures.py.
  const auto& cpu = summary["host_cpu"];
  EXPECT_EQ(cpu["cpus"].get<int>(), sysconf(_SC_NPROCESSORS_ONLN)) << cpu;
  for (const char* share : {"busy_percent", "idle_percent", "steal_percent"}) {
    EXPECT_GE(cpu[share].get<double>(), 0.0) << share << " " << cpu;
    EXPECT_LE(cpu[share].get<double>(), 100.0 + 1e-9) << share << " " << cpu;
  }
  EXPECT_NEAR(
      cpu["busy_percent"].get<double>() + cpu["idle_percent"].get<double>() + cpu["steal_percent"].get<double>(), 100.0,
      1e-6)
      << cpu;
  int64_t all_misses = 0;
  for (const auto& p : summary["processes"])
    for (const auto& [component, t] : p["timing"].items()) all_misses += t["deadline_misses"].get<int64_t>();
  // The host's figures are printed where they may explain deadline misses (host/host_measurement.h).
  EXPECT_EQ(log.find("CPUs during the run: busy ") != std::string::npos, all_misses > 0) << all_misses << "\n" << log;
  EXPECT_EQ(log.find("kernel threads ran ") != std::string::npos, all_misses > 0) << log;
  // The kernel's own threads over the same span (host/kernel_threads.h): the
  // top ones, most first, within the total; at most every CPU for the span.
  const auto& kernel = summary["kernel_threads"];
  ASSERT_TRUE(kernel.is_object()) << summary.dump();
  EXPECT_GT(kernel["over_seconds"].get<double>(), 12.0) << "a 12 s real-time run" << kernel;
  EXPECT_LE(kernel["seconds"].get<double>(), kernel["over_seconds"].get<double>() * cpu["cpus"].get<int>()) << kernel;
  double listed = 0, previous = 1e9;
  for (const auto& t : kernel["top"]) {
    EXPECT_FALSE(t["name"].get<std::string>().empty()) << kernel;
    EXPECT_LE(t["seconds"].get<double>(), previous) << kernel;
    previous = t["seconds"].get<double>();
    listed += previous;
  }
  EXPECT_LE(listed, kernel["seconds"].get<double>() + 1e-9) << kernel;
  // The host's DAMON as the launch found it (host/host_damon.h): recorded, and warned of when on.
  const auto& damon = summary["host_damon"];
  ASSERT_TRUE(damon.is_object() && damon["kdamonds_on"].is_array()) << summary.dump();
  EXPECT_EQ(damon["kdamonds_on"].empty(), log.find("the host's DAMON is on (") == std::string::npos) << log;
  // ... and second by second beside the misses so far (host/host_cpu_timeline.h):
  // at most a row a second, the last at the end of the span; the rows'
  // kernel-thread time adds up to the summary's.
  {
    std::istringstream rows(testing::read_file(dir + "/out/host_cpu.csv"));
    std::string row;
    std::getline(rows, row);
    EXPECT_EQ(row, "seconds,busy_percent,idle_percent,steal_percent,deadline_misses,kernel_threads_ms,tick_ns");
    int n = 0;
    double last_t = 0, kernel_ms_sum = 0, first_t = -1;
    int64_t last_misses = 0;
    long long first_tick_ns = 0;
    while (std::getline(rows, row)) {
      double t, busy, idle, steal, kernel_ms;
      long long misses, tick_ns;
      ASSERT_EQ(std::sscanf(row.c_str(), "%lf,%lf,%lf,%lf,%lld,%lf,%lld", &t, &busy, &idle, &steal, &misses, &kernel_ms,
                            &tick_ns),
                7)
          << row;
      EXPECT_GT(t, last_t) << row;
      if (n > 0 && rows.peek() != EOF) {
        EXPECT_GE(t - last_t, 0.999) << "rows a second apart at least, but the last: " << row;
      }
      // tick_ns: the same reading on the monotonic clock (the miss log's), so it moves with `seconds`.
      if (first_t < 0) first_t = t, first_tick_ns = tick_ns;
      EXPECT_NEAR(1e-9 * static_cast<double>(tick_ns - first_tick_ns), t - first_t, 0.002) << row;
      if (!std::isnan(busy)) {  // nan: no CPU tick in the interval (a last row of a few milliseconds)
        EXPECT_NEAR(busy + idle + steal, 100.0, 0.05) << row;
      }
      EXPECT_GE(misses, last_misses) << row;
      EXPECT_GE(kernel_ms, 0.0) << row;
      kernel_ms_sum += kernel_ms;
      last_t = t;
      last_misses = misses;
      ++n;
    }
    EXPECT_GE(n, 1) << "the last row, at the end of the span";
    EXPECT_LE(n, 12 + 2) << "a 12 s run: at most a row a second, and the last";
    EXPECT_NEAR(last_t, kernel["over_seconds"].get<double>(), 0.002) << "the last row ends the span";
    EXPECT_NEAR(kernel_ms_sum, 1e3 * kernel["seconds"].get<double>(), 0.001 * n) << kernel;
    EXPECT_LE(last_misses, all_misses);
  }
  for (const auto& p : summary["processes"]) {
    const std::string name = p["process"];
    const auto last = nlohmann::json::parse(testing::read_file(dir + "/out/processes/" + name + ".status"));
    int64_t misses = 0;
    for (const auto& [component, t] : p["timing"].items()) misses += t["deadline_misses"].get<int64_t>();
    EXPECT_EQ(last["deadline_misses"].get<int64_t>(), misses) << name;
    EXPECT_EQ(last["step"].get<int64_t>(), p["steps_completed"].get<int64_t>() - 1) << name;
    EXPECT_EQ(last["steps"], 12000) << name;
    EXPECT_GT(last["worst_input_age_us"].get<double>(), 0) << name;
    // The process's own CPU over its steps (every thread's; host/host_cpu.h):
    // some, and no more than all CPUs for the whole time.
    const double cpu = p["run_cpu_seconds"]["user"].get<double>() + p["run_cpu_seconds"]["system"].get<double>();
    EXPECT_GT(cpu, 0.0) << name;
    EXPECT_LT(cpu, p["run_seconds"].get<double>() * sysconf(_SC_NPROCESSORS_ONLN) + 0.1) << name;
    // Who resumed the loop (dds/loop_fiber.h): every step ran after a resume.
    // How rarely the loop thread had to wake for nothing is the host's to
    // move (scripts/bench_host_figures.py); the mechanism is LoopFiber.*'s.
    if (p.contains("loop_resumes")) {
      const auto& r = p["loop_resumes"];
      EXPECT_GE(r["on_loop_thread"].get<int64_t>() + r["on_receive_thread"].get<int64_t>(), 1) << name << ": " << r;
      for (const char* counter : {"loop_thread_rearmed", "loop_thread_idle_wakeups"}) {
        EXPECT_GE(r[counter].get<int64_t>(), 0) << name << ": " << r;
      }
    }
    // dds.batch_writes is for lockstep: in real time every sample leaves as it is written.
    EXPECT_FALSE(p.contains("batched_writes")) << name << ": " << p.dump();
    // The timing distributions: one compute time per computed step (a step
    // is skipped only with a missed input), in 1-us bins.
    std::map<std::string, int64_t> computed;
    std::istringstream rows(testing::read_file(dir + "/out/processes/" + name + ".timing.csv"));
    std::string row;
    std::getline(rows, row);
    EXPECT_EQ(row, "component,quantity,us,count");
    while (std::getline(rows, row)) {
      std::vector<std::string> f;
      std::istringstream fields(row);
      for (std::string x; std::getline(fields, x, ',');) f.push_back(x);
      ASSERT_EQ(f.size(), 4u) << row;
      if (f[1] == "compute") computed[f[0]] += std::stoll(f[3]);
    }
    for (const auto& [component, t] : p["timing"].items()) {
      EXPECT_LE(computed[component], t["steps"].get<int64_t>()) << component;
      EXPECT_GE(computed[component], t["steps"].get<int64_t>() - t["deadline_misses"].get<int64_t>()) << component;
    }
  }
  // scripts/plot_timing.py draws them.
  const std::string repo =
      std::filesystem::path(testing::repo_deployment_path("paper.yaml")).parent_path().parent_path();
  ASSERT_EQ(std::system(("/usr/bin/python3 " + repo + "/scripts/plot_timing.py " + dir + "/out > /dev/null").c_str()),
            0);
  for (const char* png : {"/out/timing_input_age.png", "/out/timing_compute.png"})
    EXPECT_GT(std::filesystem::file_size(dir + png), 10000u) << png;
  remove_unless_failed(dir);
}

}  // namespace
}  // namespace sbw

namespace sbw {
namespace {

// realtime.offset_us: a process releases its steps that much after t0 + k T,
// t0 agreed by every process: the logger's step 0 is released exactly 600 us
// after the rig's and the ECU's. What the offset does to the age of its
// inputs is the host's to move: scripts/bench_host_figures.py measures it.
TEST(Realtime, AReleaseOffsetDelaysTheProcessByThatMuch) {
  const std::string dir = testing::make_temp_dir("rt_offset");
  const pid_t pid = testing::start_process(
      {SBW_BINARY, "launch", testing::repo_deployment_path("paper-hil.yaml"), "--out", dir + "/out", "--domain-id",
       "55", "--duration", "2", "--quiet", "--set", "mode=realtime", "--set", "dds.implementation=cyclonedds", "--set",
       "components.recorder.realtime={offset_us: 600}", "--set", "components.metrics.realtime={offset_us: 600}"},
      dir + "/launch.log");
  const int status = testing::wait_process(pid, 60);
  ASSERT_TRUE(WIFEXITED(status)) << testing::read_file(dir + "/launch.log");
  const std::map<std::string, int64_t> release = step0_releases(dir + "/out", {"rig", "ecu", "logger"});
  ASSERT_EQ(release.size(), 8u) << "every component's steps in the miss logs";
  for (const char* c : {"sensor", "reference", "observer", "controller", "fault_injector"})
    EXPECT_EQ(release.at(c), release.at("plant")) << c;
  for (const char* c : {"recorder", "metrics"}) EXPECT_EQ(release.at(c) - release.at("plant"), 600'000) << c;
  remove_unless_failed(dir);
}

// `sbw launch` of paper-distributed.yaml into `out` in real time over Cyclone
// DDS for `seconds`, with these --set overrides too.
std::vector<std::string> realtime_launch(const std::string& out, const char* domain, const char* seconds,
                                         const std::vector<std::string>& sets) {
  std::vector<std::string> argv = {SBW_BINARY,
                                   "launch",
                                   testing::repo_deployment_path("paper-distributed.yaml"),
                                   "--out",
                                   out,
                                   "--domain-id",
                                   domain,
                                   "--duration",
                                   seconds,
                                   "--quiet",
                                   "--set",
                                   "mode=realtime",
                                   "--set",
                                   "dds.implementation=cyclonedds"};
  for (const std::string& s : sets) argv.insert(argv.end(), {"--set", s});
  return argv;
}

// Over DDS, a plant late for 20 steps (timing.overrun, 3 ms a step) delivers
// its states after the sensor's deadlines: the sensor skips those steps
// (late_state: skip) rather than measure an old state. Each of its deadline
// misses is such a skipped step, and no other process skips one.
TEST(Realtime, ASensorInItsOwnProcessSkipsTheStepsWhoseStateCameLate) {
  const std::string dir = testing::make_temp_dir("rt_late_state_launch");
  const pid_t pid = testing::start_process(
      realtime_launch(dir + "/out", "42", "3",
                      {"components.plant.realtime.pause_after_us=0",
                       "faults.slow_plant={kind: timing.overrun, target: plant, schedule: {once: {start: 1.0, "
                       "duration: 0.02}}, params: {extra: 0.003}}"}),
      dir + "/launch.log");
  const int status = testing::wait_process(pid, 60);
  ASSERT_TRUE(WIFEXITED(status)) << testing::read_file(dir + "/launch.log");
  const auto summary = nlohmann::json::parse(testing::read_file(dir + "/out/summary.json"));
  const auto& realtime = summary["realtime"];
  EXPECT_EQ(realtime["plant"]["fault_delayed_steps"], 20);
  const auto& sensor = realtime["sensor"];
  EXPECT_EQ(sensor["steps"], 3000);
  // The plant's slow steps hold the loop up from step 1000; late states elsewhere would be the host's.
  if (const std::string why = host_did_not_keep_real_time(dir + "/out", 1000, 1200, 0.03); !why.empty())
    GTEST_SKIP() << why;
  // 20 steps 2 ms past their period put the plant 40 ms behind.
  EXPECT_GE(sensor["stale_skipped_steps"].get<int64_t>(), 20) << sensor.dump();
  EXPECT_EQ(sensor["stale_skipped_steps"], sensor["deadline_misses"]) << sensor.dump();
  for (const auto& [name, t] : realtime.items()) {
    if (name == "sensor") continue;
    EXPECT_EQ(t["stale_skipped_steps"], 0) << name;
  }
  remove_unless_failed(dir);
}

// A sensor 100 ms behind its plant (two steps of 50 ms, timing.overrun)
// catches up on the states of the steps it missed and measures each of those
// steps from its own state. Its steps run on the receive thread, which took
// in nothing while it ran them: each late step now waits up to 1 ms for what
// that thread has received (kReceivedDeliveryWait, dds_transport.cc). Before,
// the sensor found no state and skipped every step it was behind on (50 of
// these 98 measured).
TEST(Realtime, AProcessFarBehindItsProducerStillGetsTheSamplesOfTheStepsItMissed) {
  const std::string dir = testing::make_temp_dir("rt_far_behind");
  const pid_t pid = testing::start_process(
      realtime_launch(dir + "/out", "46", "3",
                      {"dds.observers=after_run",
                       "components.sensor.realtime.cpus=[0]",  // its busy step must not hold up the plant on CPU 1
                       "components.sensor.realtime.pause_after_us=0",  // nor pause the run: it catches up
                       "faults.stalled_sensor={kind: timing.overrun, target: sensor, schedule: {once: {start: 1.5, "
                       "duration: 0.002}}, params: {extra: 0.05}}"}),
      dir + "/launch.log");
  const int status = testing::wait_process(pid, 60);
  ASSERT_TRUE(WIFEXITED(status)) << testing::read_file(dir + "/launch.log");
  const auto summary = nlohmann::json::parse(testing::read_file(dir + "/out/summary.json"));
  const auto& sensor = summary["realtime"]["sensor"];
  // The sensor's two slow steps hold the loop up to step 1600; a host that
  // could not keep the loop in time elsewhere would hold it up here too.
  if (const std::string why = host_did_not_keep_real_time(dir + "/out", 1500, 1700, 0.03); !why.empty())
    GTEST_SKIP() << why;
  EXPECT_EQ(sensor["fault_delayed_steps"], 2) << "two steps of 50 ms";
  // After the run the recording has each producer's own samples: a skipped
  // measurement shows as the one before it, not the state of its step.
  const auto rec = testing::read_recording(dir + "/out/recording.csv");
  const std::size_t t = rec.column("t"), y = rec.column("y"), delta_f = rec.column("delta_f");
  int caught_up = 0, rows = 0;
  for (const auto& row : rec.rows) {
    if (row[t] < 1.5015 || row[t] > 1.5995) continue;  // steps 1502-1599: the sensor ran them late
    ++rows;
    caught_up += row[y] == row[delta_f] ? 1 : 0;  // the sensor measures its state exactly
  }
  EXPECT_EQ(rows, 98);
  EXPECT_GE(caught_up, 95) << "of the 98 steps the sensor ran after its two 50 ms steps; " << sensor.dump();
  remove_unless_failed(dir);
}

// The step of `process`'s status file (launch/live_status.h), -1 before it is written.
int64_t status_step(const std::string& out, const std::string& process) {
  std::ifstream in(out + "/processes/" + process + ".status");
  const auto j = nlohmann::json::parse(in, nullptr, false);
  return j.is_object() ? j.value("step", int64_t{-1}) : -1;
}

// The whole loop stopped for 40 ms (SIGSTOP of its six processes, as when the
// host stops the one vCPU they run on). On resuming, each process runs the
// steps it is behind on at once, and a reader behind its producer must still
// find the samples of the steps it missed (kRealtimeSamplesKept,
// dds_transport.cc): with only the lockstep window (36 steps) the plant
// found none older than the fault injector's last 36 torques and applied its
// initial one, zero, for a dozen steps, and the run diverged after most such
// stalls of 50 ms (docs/benchmarks/distributed-experiments.md, "A stall of the whole loop").
const char* const kLoopComponents[] = {"reference", "plant", "sensor", "observer", "controller", "fault_injector"};

// A 4 s real-time launch of paper-distributed.yaml (these --set overrides
// too) whose six loop processes are stopped together for `stall` after
// step 1500 (SIGSTOP, SIGCONT), as when the host stops the vCPU they run on.
// The log is in DIR/launch.log.
struct StalledLaunch {
  int status = -1;               // the launcher's wait status
  double stall_ms = -1;          // how long the processes were stopped, measured (at least `stall`)
  int64_t stopped_at_step = -1;  // the step due when they were stopped (from the miss logs' releases)
};
StalledLaunch launch_with_a_stall_of_the_loop(const std::string& dir, const char* domain,
                                              std::chrono::milliseconds stall, const std::vector<std::string>& sets) {
  const std::string out = dir + "/out";
  std::vector<std::string> all_sets = {"dds.observers=after_run"};
  all_sets.insert(all_sets.end(), sets.begin(), sets.end());
  const pid_t launcher = testing::start_process(realtime_launch(out, domain, "4", all_sets), dir + "/launch.log");
  const auto give_up = Clock::now() + std::chrono::seconds(60);
  while (status_step(out, "plant") < 1500 && Clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::vector<pid_t> loop;
  for (const char* p : kLoopComponents)
    for (pid_t pid : component_processes(p, out)) loop.push_back(pid);
  StalledLaunch r;
  Clock::time_point stopped{};
  if (loop.size() != 6u) {
    kill(launcher, SIGTERM);
    ADD_FAILURE() << "not 6 loop processes but " << loop.size() << ":\n" << testing::read_file(dir + "/launch.log");
  } else {
    stopped = Clock::now();
    for (pid_t pid : loop) kill(pid, SIGSTOP);
    std::this_thread::sleep_for(stall);
    for (pid_t pid : loop) kill(pid, SIGCONT);
    r.stall_ms = std::chrono::duration<double, std::milli>(Clock::now() - stopped).count();
  }
  r.status = testing::wait_process(launcher, 60);
  const std::map<std::string, int64_t> release = step0_releases(out, {"plant"});
  if (release.count("plant") && r.stall_ms >= 0)
    r.stopped_at_step = (steady_ns(stopped) - release.at("plant")) / 1'000'000;
  return r;
}

TEST(Realtime, AfterAStallOfTheWholeLoopEveryReaderStillGetsTheSamplesOfTheStepsItMissed) {
  const std::string dir = testing::make_temp_dir("rt_loop_stall");
  const std::string out = dir + "/out";
  std::vector<std::string> catch_up;  // no pause: each process runs the steps it slept through
  for (const char* c : kLoopComponents)
    catch_up.push_back(std::string("components.") + c + ".realtime.pause_after_us=0");
  const StalledLaunch l = launch_with_a_stall_of_the_loop(dir, "61", std::chrono::milliseconds(40), catch_up);
  const int status = l.status;
  const std::string log = testing::read_file(dir + "/launch.log");
  ASSERT_TRUE(WIFEXITED(status)) << log;
  const auto summary = nlohmann::json::parse(testing::read_file(out + "/summary.json"));
  // The loop survives a stall shorter than its inputs' 50-step limit; a
  // longer one (the test held up), or the host's own stalls on top, are not
  // what this test is about.
  if (l.stall_ms > 45.0)
    GTEST_SKIP() << "the loop was stopped " << l.stall_ms << " ms, not 40: this test's process was held up";
  if (const std::string why = host_did_not_keep_real_time(out, l.stopped_at_step, l.stopped_at_step + 300, 0.03);
      !why.empty())
    GTEST_SKIP() << why;
  // The torque is never zero in this scenario once the loop runs (a
  // fail-safe zero needs an input 50 steps stale; the stall is 40).
  const auto rec = testing::read_recording(out + "/recording.csv");
  const std::size_t t = rec.column("t"), tau = rec.column("tau_motor");
  int zero_torques = 0;
  for (const auto& row : rec.rows) zero_torques += row[t] > 0.1 && row[tau] == 0.0 ? 1 : 0;
  EXPECT_EQ(zero_torques, 0) << summary["realtime"]["plant"].dump();
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the loop caught up inside its funnel\n" << log;
  EXPECT_EQ(summary["verdict"], "held") << log;
  for (const char* c : kLoopComponents) EXPECT_EQ(summary["realtime"][c]["pauses"], 0) << c;
  remove_unless_failed(dir);
}

// The same loop stopped for 100 ms, which it does not survive catching up
// (its inputs go stale after 50 steps; scripts/bench_loop_stall.py: 0 of 3
// runs), with realtime.pause_after_us, as paper-distributed.yaml has it: the
// first process to run again moves every release later by the whole periods
// it is behind, the others follow, and the run goes on inside its funnel,
// with the pause counted and in the miss log.
TEST(Realtime, AStallOfTheWholeLoopLongerThanItsPauseLimitPausesTheRunInsteadOfHoldingTorques) {
  const std::string dir = testing::make_temp_dir("rt_loop_pause");
  const std::string out = dir + "/out";
  const StalledLaunch l = launch_with_a_stall_of_the_loop(dir, "62", std::chrono::milliseconds(100), {});
  const int status = l.status;
  const std::string log = testing::read_file(dir + "/launch.log");
  ASSERT_TRUE(WIFEXITED(status)) << log;
  const auto summary = nlohmann::json::parse(testing::read_file(out + "/summary.json"));
  // Every process followed the pause: its miss log says from which step its releases moved.
  for (const char* c : kLoopComponents)
    EXPECT_NE(testing::read_file(out + "/processes/" + c + ".misses.csv").find(std::string(c) + ",release_shift,"),
              std::string::npos)
        << c;
  // Paused for the whole periods it was behind, beyond the 20 ms limit (at
  // least 80 ms of the 100 it was stopped): each process's share of them.
  int64_t pauses = 0;
  double paused_ms = 0;
  for (const char* c : kLoopComponents) {
    pauses += summary["realtime"][c]["pauses"].get<int64_t>();
    paused_ms += summary["realtime"][c]["paused_ms"].get<double>();
  }
  EXPECT_GE(pauses, 1);
  EXPECT_GE(paused_ms, 80.0) << "whole periods of the 100 ms it was behind, less the 20 ms limit at most";
  // That the run then went on inside its funnel needs a host that kept the
  // loop in time otherwise; it may also have paused for the host's stalls.
  if (const std::string why = host_did_not_keep_real_time(out, l.stopped_at_step, l.stopped_at_step + 300, 0.03);
      !why.empty())
    GTEST_SKIP() << why;
  EXPECT_LE(paused_ms, 1000.0 + l.stall_ms);
  EXPECT_EQ(WEXITSTATUS(status), 0) << log;
  EXPECT_EQ(summary["verdict"], "held") << log;
  remove_unless_failed(dir);
}

// --wakeup-probe (host/wakeup_probe.h): the launcher measures the machine's
// own wake-ups at 1 kHz (SCHED_FIFO 99 as root) in the same seconds as the
// loop - host_cpu.csv's probe columns, row by row, add up to summary.json's
// wakeup_probe, which counts at most a wake-up per CPU and period of the
// span, and the launch prints it.
TEST(Realtime, AWakeupProbeCountsTheMachinesWakeUpsBesideTheRun) {
  const std::string dir = testing::make_temp_dir("rt_probe");
  const pid_t launcher = testing::start_process(
      {SBW_BINARY, "launch", testing::repo_deployment_path("paper-hil.yaml"), "--out", dir + "/out", "--domain-id",
       "58", "--duration", "4", "--set", "mode=realtime", "--set", "dds.implementation=cyclonedds", "--wakeup-probe"},
      dir + "/launch.log");
  const int status = testing::wait_process(launcher, 90);
  const std::string log = testing::read_file(dir + "/launch.log");
  ASSERT_TRUE(WIFEXITED(status)) << log;
  const auto summary = nlohmann::json::parse(testing::read_file(dir + "/out/summary.json"));
  const auto& probe = summary["wakeup_probe"];
  ASSERT_TRUE(probe.is_object()) << summary.dump();
  const int64_t wakeups = probe["wakeups"].get<int64_t>(), late = probe["later_than_500us"].get<int64_t>();
  const double over_ms = 1e3 * summary["kernel_threads"]["over_seconds"].get<double>();  // the supervised span
  // A thread per CPU the launcher may run on, each pinned to its CPU.
  cpu_set_t allowed;
  ASSERT_EQ(sched_getaffinity(0, sizeof allowed, &allowed), 0);
  const int cpus = CPU_COUNT(&allowed);
  ASSERT_EQ(probe["per_cpu"].size(), static_cast<std::size_t>(cpus)) << probe;
  // The periods due in the measured span, which is the summary's span
  // (host/host_measurement.h). A probe's thread counts a wake-up for every
  // period it was due, on time or late, never one not yet due; whether it
  // kept up with them is the host's (a starved thread counts its backlog
  // later, or not before it is stopped).
  const int64_t periods = probe["periods"].get<int64_t>(), late_periods = probe["periods_with_a_late_wakeup"];
  EXPECT_NEAR(static_cast<double>(periods), over_ms, 2.0) << probe;
  EXPECT_LE(wakeups, cpus * (periods + 2)) << probe;
  EXPECT_GE(wakeups, 1) << probe;
  EXPECT_LE(late, wakeups);
  EXPECT_GE(probe["max_late_us"].get<double>(), 0.0);
  int64_t late_per_cpu = 0, most_late_on_one = 0;
  for (const auto& c : probe["per_cpu"]) {
    EXPECT_TRUE(CPU_ISSET(c["cpu"].get<int>(), &allowed)) << c;
    late_per_cpu += c["later_than_500us"].get<int64_t>();
    most_late_on_one = std::max(most_late_on_one, c["later_than_500us"].get<int64_t>());
  }
  EXPECT_LE(late_per_cpu, late + cpus) << probe;
  EXPECT_LE(late_periods, late_per_cpu) << "a period late on two CPUs is one period";
  EXPECT_GE(late_periods, most_late_on_one);
  // Every late wake-up of the span, one line each, on one of those CPUs.
  std::istringstream lines(testing::read_file(dir + "/out/wakeup_probe.csv"));
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "cpu,scheduled_ns,late_us");
  int64_t listed = 0;
  while (std::getline(lines, line)) {
    int cpu = -1;
    long long due_ns = 0;
    double late_us = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%d,%lld,%lf", &cpu, &due_ns, &late_us), 3) << line;
    EXPECT_TRUE(CPU_ISSET(cpu, &allowed)) << line;
    EXPECT_GT(late_us, 500.0) << line;
    ++listed;
  }
  EXPECT_EQ(listed, late_per_cpu);
  // The miss log: per component the steps it ran, and runs of missed and
  // overrun steps that add up to the counts in its process's result.
  for (const std::string process : {"rig", "ecu"}) {
    const auto result = nlohmann::json::parse(testing::read_file(dir + "/out/processes/" + process + ".json"));
    std::map<std::string, int64_t> ran, missed, overran;
    int64_t step0_release = -1;
    for (const MissRun& r : read_miss_log(dir + "/out/processes/" + process + ".misses.csv")) {
      EXPECT_GE(r.steps, 1) << r.component << " " << r.kind;
      if (r.kind == "steps") {
        ran[r.component] = r.steps;
        step0_release = r.release;
      } else {
        EXPECT_EQ(r.release, step0_release + r.first * 1'000'000)
            << "step k is released k periods after step 0: " << r.component << " " << r.kind << " " << r.first;
        (r.kind == "deadline_miss" ? missed : overran)[r.component] += r.steps;
      }
    }
    ASSERT_FALSE(result["timing"].empty()) << result.dump();
    for (const auto& [component, t] : result["timing"].items()) {
      SCOPED_TRACE(process + "/" + component);
      EXPECT_EQ(ran[component], t["steps"].get<int64_t>());
      EXPECT_EQ(missed[component], t["deadline_misses"].get<int64_t>());
      EXPECT_EQ(overran[component], t["overruns"].get<int64_t>());
    }
  }
  // At SCHED_FIFO 99 where allowed: the loop's threads cannot delay it.
  const std::string policy = geteuid() == 0 ? "SCHED_FIFO 99" : "SCHED_OTHER";
  EXPECT_EQ(probe["policy"], policy);
  EXPECT_NE(log.find("the machine's own wake-ups (--wakeup-probe, 1 kHz, " + policy + "): " + std::to_string(late) +
                     " of " + std::to_string(wakeups) + " later than 500 us"),
            std::string::npos)
      << log;
  // host_cpu.csv's probe columns: the rows add up to the summary's counts,
  // the last row ending the span (host/host_measurement.h).
  std::istringstream rows(testing::read_file(dir + "/out/host_cpu.csv"));
  std::string row;
  std::getline(rows, row);
  EXPECT_EQ(row,
            "seconds,busy_percent,idle_percent,steal_percent,deadline_misses,kernel_threads_ms,probe_wakeups,"
            "probe_late_wakeups,probe_max_late_us,tick_ns");
  int64_t row_wakeups = 0, row_late = 0;
  double row_max_late_us = 0;
  int n = 0;
  while (std::getline(rows, row)) {
    double t, busy, idle, steal, kernel_ms, max_late_us;
    long long misses, w, l;
    ASSERT_EQ(std::sscanf(row.c_str(), "%lf,%lf,%lf,%lf,%lld,%lf,%lld,%lld,%lf", &t, &busy, &idle, &steal, &misses,
                          &kernel_ms, &w, &l, &max_late_us),
              9)
        << row;
    EXPECT_GE(w, 0) << row;
    EXPECT_LE(l, w) << row;
    row_wakeups += w;
    row_late += l;
    row_max_late_us = std::max(row_max_late_us, max_late_us);
    ++n;
  }
  EXPECT_GE(n, 1) << "the last row, at the end of the span";
  EXPECT_LE(n, 4 + 2) << "a 4 s run: at most a row a second, and the last";
  EXPECT_EQ(row_wakeups, wakeups);
  EXPECT_EQ(row_late, late);
  EXPECT_NEAR(row_max_late_us, probe["max_late_us"].get<double>(), 0.051);
  remove_unless_failed(dir);
}

}  // namespace
}  // namespace sbw
