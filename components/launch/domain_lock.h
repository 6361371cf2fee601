#pragma once
// One launch per DDS domain on a host. Two launches on one domain break each
// other (their participants discover each other and their samples collide),
// so a launch holds an advisory lock on /tmp/sbw-dds-domain-N.lock for its
// whole life; a second launch on the same domain is refused with the pid and
// output directory of the first. The kernel drops the lock when the holder
// dies, however it dies. Other hosts on the network are not seen by this
// check (docs/benchmarks/distributed-experiments.md).

#include <cstdint>
#include <string>

namespace sbw {

class DomainLock {
 public:
  // Throws ConfigError naming the holder if the domain is in use here.
  // `host`: the deployment host a `launch --host` runs (its own lock, so the
  // hosts of one run can share a machine, as network namespaces do).
  DomainLock(int64_t domain_id, const std::string& host, const std::string& out_dir);
  ~DomainLock();
  DomainLock(const DomainLock&) = delete;
  DomainLock& operator=(const DomainLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace sbw
