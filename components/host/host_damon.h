#pragma once
// Whether the host's DAMON (the kernel's data access monitor) runs, read
// from its sysfs interface. While a DAMON context samples memory, the
// loop's threads on the other vCPU of a VM run their pieces much longer
// without being preempted, the loop misses several times as often, and
// cyclictest does not see it (docs/benchmarks/distributed-experiments.md,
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
