#pragma once
// `sbw launch F --out DIR`: one child process per process of the deployment
// on this host (components grouped by their `process:` key; default one per
// component), supervised until all end, their results merged into
// DIR/summary.json in the format of a one-process run, plus the per-process
// outcomes. Each child writes DIR/processes/PROCESS.json; the one that runs
// the recorder writes DIR/recording.csv.

#include <atomic>
#include <optional>
#include <string>

#include "host/host_measurement.h"
#include "run/run.h"
#include "deployment/deployment.h"
#include "runtime/registry.h"
#include "deployment/transport_registry.h"

namespace sbw {

struct LaunchOptions {
  std::string out_dir;
  std::string host;        // only the processes placed on this host ("" = all)
  std::string executable;  // path of the sbw binary to start children with
  std::atomic<bool>* stop = nullptr;
  const std::atomic<int>* stop_signal = nullptr;  // the signal that set *stop, named in the summary
  // The run-id nonce of the children (component_process.h). 0: a random one
  // for a launch of every process; with `host`, 0 stays 0 (the hosts of one
  // run must agree: give every host's launch the same --run-nonce).
  uint64_t run_nonce = 0;
  // "[ADDRESS:]PORT": the process of the first recorder serves the live view,
  // and paces a lockstep run to `live_rate` times real time (0: unpaced).
  std::string live;
  double live_rate = 1.0;
  // A real-time run prints a live status line (step, deadline misses, worst input age).
  bool status_line = false;
  // Logs "launching ..." once the deployment passed the checks a launch makes
  // before it starts a process (so that a refused launch says only why).
  bool announce = false;
  // The metrics component's trajectory files (--golden, --save-trajectory),
  // given to every process: the one that holds run_metrics uses them.
  std::string golden, save_trajectory;
  // A real-time run measures the machine's own wake-ups beside the loop
  // (host/wakeup_probe.h): host_cpu.csv's probe columns, summary.json's wakeup_probe.
  bool wakeup_probe = false;
};

struct LaunchReport {
  RunReport run;
  int exit_code = 0;
  double launch_to_step0_seconds = -1;  // slowest process, from launch to starting step 0
  // This host while the processes on the network ran (host/host_measurement.h).
  HostFigures host;
};

LaunchReport launch_deployment(const Deployment& d, const ComponentRegistry& components,
                               const TransportRegistry& transports, const LaunchOptions& options);

}  // namespace sbw
