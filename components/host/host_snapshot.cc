#include "host/host_snapshot.h"

#include "runtime/transport.h"  // steady_ns

namespace sbw {

HostSnapshot take_host_snapshot(WakeupProbe* probe) {
  HostSnapshot s;
  s.at = std::chrono::steady_clock::now();
  s.at_ns = steady_ns(s.at);
  s.cpu = read_host_cpu();
  s.kernel_threads = read_kernel_threads();
  if (probe != nullptr) s.probe_since_last = probe->take();
  return s;
}

}  // namespace sbw
