#include "launch/supervisor.h"

#include <fmt/format.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <thread>

namespace sbw {
namespace {

using Clock = std::chrono::steady_clock;

pid_t spawn(const std::vector<std::string>& argv) {
  const pid_t parent = getpid();
  pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    // A child never outlives its launcher: a SIGKILLed launcher cannot stop
    // its children, so the kernel sends them SIGTERM (they stop at the next
    // step with their files written). The parent check closes the window in
    // which the launcher died before prctl.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(128 + SIGTERM);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    std::fprintf(stderr, "exec %s failed: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  return pid;
}

}  // namespace

bool ChildExit::ok() const { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }

std::string ChildExit::describe() const {
  if (WIFSIGNALED(status))
    return fmt::format("killed by signal {} ({})", WTERMSIG(status), strsignal(WTERMSIG(status)));
  return fmt::format("exit code {}", WEXITSTATUS(status));
}

std::vector<ChildExit> supervise(const std::vector<ChildSpec>& children, const SupervisionPolicy& policy) {
  struct Running {
    pid_t pid = -1;
    bool running = true;
  };
  std::vector<Running> procs;
  std::vector<ChildExit> exits;
  for (const ChildSpec& c : children) {
    procs.push_back({spawn(c.argv), true});
    exits.push_back({c.name, 0});
  }
  std::optional<Clock::time_point> first_failure;
  bool terminated = false, killed = false, forwarded = false;
  for (;;) {
    bool any_running = false;
    for (std::size_t i = 0; i < procs.size(); ++i) {
      if (!procs[i].running) continue;
      int status = 0;
      if (waitpid(procs[i].pid, &status, WNOHANG) == procs[i].pid) {
        procs[i].running = false;
        exits[i].status = status;
        if (!exits[i].ok() && !first_failure) first_failure = Clock::now();
      } else {
        any_running = true;
      }
    }
    if (!any_running) break;
    if (policy.stop != nullptr && policy.stop->load() && !forwarded) {
      for (const Running& p : procs)
        if (p.running) kill(p.pid, SIGTERM);
      forwarded = true;
      first_failure = Clock::now();
    }
    if (first_failure) {
      const double waited = std::chrono::duration<double>(Clock::now() - *first_failure).count();
      if (waited > policy.grace_seconds && !terminated) {
        for (const Running& p : procs)
          if (p.running) kill(p.pid, SIGTERM);
        terminated = true;
      }
      if (waited > policy.grace_seconds + 3.0 && !killed) {
        for (const Running& p : procs)
          if (p.running) kill(p.pid, SIGKILL);
        killed = true;
      }
    }
    if (policy.on_tick) policy.on_tick();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return exits;
}

}  // namespace sbw
