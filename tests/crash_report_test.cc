// A process that dies abnormally says why before it goes: the crash report
// (launch/crash_report.h) prints the signal and a backtrace to stderr and the
// process still dies by that signal, so the launcher's "killed by signal N"
// stays true and its log holds the reason.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "test_support/deployments.h"
#include "test_support/processes.h"

namespace sbw {
namespace {

TEST(CrashReport, AFatalSignalIsReportedWithABacktraceAndStillKills) {
  const std::string dir = testing::make_temp_dir("crash_report");
  const pid_t run = testing::start_process({SBW_BINARY, "run", testing::repo_deployment_path("paper.yaml"), "--out",
                                            dir, "--duration", "30", "--set", "mode=realtime", "--quiet"},
                                           dir + "/run.log");
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < until && !std::filesystem::exists(dir + "/recording.csv"))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(std::filesystem::exists(dir + "/recording.csv")) << testing::read_file(dir + "/run.log");
  ASSERT_EQ(kill(run, SIGABRT), 0);
  const int status = testing::wait_process(run, 20);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGABRT) << "status " << status;
  const std::string log = testing::read_file(dir + "/run.log");
  EXPECT_NE(log.find("fatal signal 6 (Aborted), backtrace:"), std::string::npos) << log;
  EXPECT_NE(log.find("sbw("), std::string::npos) << "no frame of the sbw binary in the backtrace:\n" << log;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sbw
