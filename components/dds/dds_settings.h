#pragma once
// The `dds:` section of a deployment (docs/deployment-format.md): how the
// processes of a distributed run (transport: dds) reach each other, and DDS
// Security. Read by the DDS transport (dds/dds_transport.h) and the launcher.

#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "runtime/config.h"

namespace sbw {

// DDS Security (docs/security.md): authentication (PKI-DH), access control
// from the deployment's wiring, AES-GCM-GMAC protection. The files are made by
// `sbw security init DEPLOYMENT` into `directory`.
struct DdsSecurity {
  bool enabled = false;
  std::string directory = "security";  // relative to the deployment file's directory
  std::string protection =
      "encrypt";  // encrypt (AES-GCM) | sign (GMAC: authenticated, readable) | none (access control only)

  // Derived at load, not part of the file: `directory` made absolute.
  std::string resolved_directory;

  template <class V>
  void visit(V& v) {
    v("enabled", enabled);
    v("directory", directory, non_empty());
    v("protection", protection, one_of({"encrypt", "sign", "none"}));
  }
};

// How a distributed (transport: dds) run talks: the `dds:` section of a
// deployment. Plain data: only the DDS transport and the launcher read it.
struct DdsSettings {
  int64_t domain_id = 0;      // keep <= ~100 (higher ids reach the ephemeral port range)
  bool shared_memory = true;  // SHM between processes of one host (UDP is always on)
  // Fast DDS data-sharing delivery between the processes of one host; off
  // by default (slower than the shared-memory transport here: docs/benchmarks/distributed-experiments.md).
  bool data_sharing = false;
  // Steps run on the middleware thread that received the sample the loop
  // waits for (dds/loop_fiber.h): one wake-up per hop instead of two.
  bool step_on_receive = true;
  // A process's data samples wait in their writer until it next waits for
  // anything (an input, a peer, a release) or ends, then leave together: a
  // process that runs several steps without waiting - in lockstep the
  // reference, ahead of the loop - sends one datagram per writer for them
  // instead of one per step. Cyclone DDS and lockstep only
  // (Internal/WriteBatch); a process that waits every step sends exactly as
  // without it.
  bool batch_writes = true;
  // "live": every process runs during the run. "after_run": processes that no
  // other process reads from (the recorder's, typically) are not on the
  // network; the others log what those read, and the launcher runs them on
  // the logs when the run is over (launch/output_log.h).
  std::string observers = "live";
  double match_timeout = 15.0;  // s: bounded wait for every peer before step 0
  double input_timeout = 5.0;   // s: a sample missing this long ends the run, naming its producer
  // s: DDS participant lease (a crashed peer is noticed after this); 0: the
  // input timeout. Shorter than the input timeout, a stalled (not dead) peer
  // would be declared lost before its late sample could arrive.
  double lease_duration = 0.0;
  int64_t lookahead = 16;  // steps a process may run ahead of the slowest peer
  DdsSecurity security;
  // Participants outside the run (a Cyclone DDS tool, a recorder, Foxglove's
  // bridge; docs/interop.md): "IPv4:PORT" of their metatraffic unicast
  // locator, announced to like a peer of the run.
  std::vector<std::string> extra_peers;
  // Topics whose producer waits, before step 0, for one reader outside the
  // run more than the run's own (so that tool gets every step from 0).
  std::vector<std::string> wait_for_readers;
  // The DDS implementation of every process (dds/middleware.h), and the
  // processes that use the other one instead (a mixed run).
  std::string implementation = "fastdds";
  std::vector<std::string> fastdds_processes, cyclonedds_processes;
  // The implementation `process` uses.
  const std::string& implementation_of(const std::string& process) const;

  template <class V>
  void visit(V& v) {
    v("domain_id", domain_id, in_domain_range());
    v("shared_memory", shared_memory);
    v("match_timeout", match_timeout, positive());
    v("input_timeout", input_timeout, positive());
    v("lease_duration", lease_duration, non_negative());
    v("lookahead", lookahead, at_least(1));
    // Written out only when on: the resolved deployment (and its hash) of an
    // unsecured run, or one without outside participants, stays what it was
    // before these settings existed.
    if constexpr (std::is_same_v<V, ParamWriter>) {
      if (security.enabled) v("security", security);
      if (!extra_peers.empty()) v("extra_peers", extra_peers);
      if (!wait_for_readers.empty()) v("wait_for_readers", wait_for_readers);
      if (data_sharing) v("data_sharing", data_sharing);
      if (!step_on_receive) v("step_on_receive", step_on_receive);
      if (!batch_writes) v("batch_writes", batch_writes);
      if (observers != "live") v("observers", observers);
      if (implementation != "fastdds") v("implementation", implementation);
      if (!fastdds_processes.empty()) v("fastdds_processes", fastdds_processes);
      if (!cyclonedds_processes.empty()) v("cyclonedds_processes", cyclonedds_processes);
    } else {
      v("security", security);
      v("extra_peers", extra_peers, ipv4_ports());
      v("wait_for_readers", wait_for_readers);
      v("data_sharing", data_sharing);
      v("step_on_receive", step_on_receive);
      v("batch_writes", batch_writes);
      v("observers", observers, one_of({"live", "after_run"}));
      v("implementation", implementation, one_of({"fastdds", "cyclonedds"}));
      v("fastdds_processes", fastdds_processes);
      v("cyclonedds_processes", cyclonedds_processes);
    }
  }
  static Check<int64_t> in_domain_range();
  static Check<std::vector<std::string>> ipv4_ports();
  double effective_lease() const { return lease_duration > 0 ? lease_duration : input_timeout; }
};

}  // namespace sbw
