#pragma once
// Whether the host's DAMON (the kernel's data access monitor) runs, read
// from its sysfs interface. On the project's test VMs a DAMON context
// samples physical memory every 500 ms, and while its kernel thread runs on
// one vCPU the loop's threads on the other run their pieces 4.5x as long
// without being preempted - a seven-process real-time loop missed 4-8x as
// often with it on, and cyclictest does not see it (docs/distributed.md,
// "DAMON's sampling slows the other CPU"). A real-time launch warns when it
// is on and says so in summary.json (`host_damon`).

#include <string>
#include <vector>

namespace sbw {

inline constexpr const char* kDamonAdmin = "/sys/kernel/mm/damon/admin/kdamonds";

// The state files of the kdamonds whose state is "on" (for example
// ".../kdamonds/0/state"), in order; empty without DAMON or its sysfs
// interface, or where it cannot be read.
std::vector<std::string> running_kdamonds(const std::string& admin = kDamonAdmin);

// The launcher's warning for them ("" when none runs).
std::string damon_warning(const std::vector<std::string>& running);

}  // namespace sbw
