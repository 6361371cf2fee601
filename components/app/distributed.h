#pragma once
// Distributed runs: one process per component over the DDS transport.
//
//   run_component_process()  what `sbw component NAME` / `sbw process NAME` do
//   launch_deployment()      what `sbw launch F --out DIR` does: one child per
//                            component of this host, then merges their results
//
// Each process writes DIR/processes/PROCESS.json; the process that runs the
// recorder writes DIR/recording.csv. Components are grouped into processes by
// their `process:` key (default: one process per component, named after it). The launcher writes DIR/summary.json
// in the format of a one-process run, plus the per-process outcomes.

#include <atomic>
#include <string>

#include "app/run.h"
#include "runtime/deployment.h"

namespace sbw {

struct ComponentProcessOptions {
  std::string name;         // a component (runs the process that holds it) or, with is_process, a process
  bool is_process = false;
  std::string out_dir;
  bool progress = false;                    // log progress every 10 %
  const std::atomic<bool>* stop = nullptr;  // set by SIGINT/SIGTERM
};

// Runs one process of `d` (its components, over DDS to the others); returns
// the exit code (0, 3 or 4). Components without `process:` each have their own.
int run_component_process(const Deployment& d, const ComponentProcessOptions& options);

struct LaunchOptions {
  std::string out_dir;
  std::string host;  // only the components placed on this host ("" = all)
  std::string executable;  // path of the sbw binary to start children with
  std::atomic<bool>* stop = nullptr;
};

struct LaunchReport {
  RunReport run;
  int exit_code = 0;
  double launch_to_step0_seconds = -1;  // slowest process, from launch to starting step 0
};

LaunchReport launch_deployment(const Deployment& d, const LaunchOptions& options);

inline constexpr const char* kProcessDir = "processes";

}  // namespace sbw
