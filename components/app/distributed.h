#pragma once
// Distributed runs: one process per component over the DDS transport.
//
//   run_component_process()  what `sbw component NAME --deployment F --out DIR` does
//   launch_deployment()      what `sbw launch F --out DIR` does: one child per
//                            component of this host, then merges their results
//
// Each component process writes DIR/processes/NAME.json; the process that runs
// the recorder writes DIR/recording.csv. The launcher writes DIR/summary.json
// in the format of a one-process run, plus the per-process outcomes.

#include <atomic>
#include <string>

#include "app/run.h"
#include "runtime/deployment.h"

namespace sbw {

struct ComponentProcessOptions {
  std::string component;
  std::string out_dir;
  bool progress = false;                    // log progress every 10 %
  const std::atomic<bool>* stop = nullptr;  // set by SIGINT/SIGTERM
};

// Runs one component of `d` in this process; returns the exit code (0, 3 or 4).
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
