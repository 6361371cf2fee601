#pragma once
// Supervising the child processes of a launch: start them, wait for them,
// and after the first abnormal end (or a stop request) give the others a
// grace period to stop on their own before terminating, then killing them.

#include <sys/types.h>

#include <atomic>
#include <functional>
#include <string>
#include <vector>

namespace sbw {

struct ChildSpec {
  std::string name;               // the process name
  std::vector<std::string> argv;  // argv[0] is the executable
};

struct ChildExit {
  std::string name;
  int status = 0;                // as from waitpid
  bool ok() const;               // exited with 0
  std::string describe() const;  // "exit code 3", "killed by signal 9 (Killed)"
};

struct SupervisionPolicy {
  double grace_seconds = 10;                // after the first failure, before SIGTERM; SIGKILL 3 s later
  const std::atomic<bool>* stop = nullptr;  // forwarded to the children as SIGTERM
  std::function<void()> on_tick;            // called about every 20 ms while children run
};

// Starts every child, waits until all have ended; the exits in the order of `children`.
std::vector<ChildExit> supervise(const std::vector<ChildSpec>& children, const SupervisionPolicy& policy);

}  // namespace sbw
