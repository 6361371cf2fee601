#pragma once
// One process of a distributed run: what `sbw component NAME` and
// `sbw process NAME` do. It builds its components exactly as a one-process
// run would (remaps included), connects them to the other processes through
// the deployment's transport, runs, and writes DIR/processes/PROCESS.json
// (its outcome, results and timing) for the launcher to merge. The process
// that runs the recorder writes DIR/recording.csv.

#include <atomic>
#include <map>
#include <string>

#include "deployment/deployment.h"
#include "runtime/registry.h"
#include "deployment/transport_registry.h"

namespace sbw {

struct ComponentProcessOptions {
  std::string name;  // a component (runs the process that holds it) or, with is_process, a process
  bool is_process = false;
  std::string out_dir;
  bool progress = false;                    // log progress every 10 %
  const std::atomic<bool>* stop = nullptr;  // set by SIGINT/SIGTERM
  // Mixed into the run id of every sample header: the launcher draws one per
  // launch, so samples of another execution of the same deployment and seed
  // (a stale process, a second launch) are rejected. 0: the run id is the
  // deployment's (hash and seed), as processes started by hand on several
  // hosts need unless they are all given the same --run-nonce.
  uint64_t run_nonce = 0;
  // BuildContext::files of its components (e.g. "live": the recorder's live view).
  std::map<std::string, std::string> files;
  // Lockstep: at most this many times real time (run/pacing_observer.h: a
  // watched run); 0: as fast as it goes. Every process waits for this one.
  double pace_rate = 0;
};

// Runs one process of `d`; returns its exit code (run/exit_codes.h).
int run_component_process(const Deployment& d, const ComponentRegistry& components, const TransportRegistry& transports,
                          const ComponentProcessOptions& options);

}  // namespace sbw
