#pragma once
// A deployment file describes one run: seed, base period, duration, mode,
// transport and the components with their type, rate, topic remapping and
// parameters. See docs/deployment-format.md. Unknown keys are errors; every
// error names the file, line and key path.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "runtime/config.h"
#include "runtime/faults.h"
#include "runtime/realtime.h"
#include "runtime/overrides.h"
#include "runtime/registry.h"

namespace sbw {

// DDS Security (docs/security.md): authentication (PKI-DH), access control
// from the deployment's wiring, AES-GCM-GMAC protection. The files are made by
// `sbw security init DEPLOYMENT` into `directory`.
struct DdsSecurity {
  bool enabled = false;
  std::string directory = "security";  // relative to the deployment file's directory
  std::string protection = "encrypt";  // encrypt (AES-GCM) | sign (GMAC: authenticated, readable) | none (access control only)

  // Derived at load, not part of the file: `directory` made absolute.
  std::string resolved_directory;

  template <class V>
  void visit(V& v) {
    v("enabled", enabled);
    v("directory", directory, non_empty());
    v("protection", protection, one_of({"encrypt", "sign", "none"}));
  }
};

// How a distributed (transport: dds) run talks. Plain data: only the DDS
// transport library interprets it.
struct DdsSettings {
  int64_t domain_id = 0;          // keep <= ~100 (higher ids reach the ephemeral port range)
  bool shared_memory = true;      // SHM between processes of one host (UDP is always on)
  // Fast DDS data-sharing delivery between the processes of one host
  // (measured slower here: 893 against 1,098 steps/s); off by default.
  bool data_sharing = false;
  // Steps run on the middleware thread that received the sample the loop
  // waits for (dds/loop_fiber.h): one wake-up per hop instead of two.
  bool step_on_receive = true;
  // A process's data samples wait in their writer until it next waits for
  // anything (an input, a peer, a release) or ends, then leave together: a
  // process that runs several steps without waiting - in lockstep the
  // reference, ahead of the loop - sends one datagram per writer for them
  // instead of one per step. Cyclone DDS only (Internal/WriteBatch); a
  // process that waits every step sends exactly as without it.
  bool batch_writes = true;
  // "live": every process runs during the run. "after_run": processes that no
  // other process reads from (the recorder's, typically) are not on the
  // network; the others log what those read, and the launcher runs them on
  // the logs when the run is over (app/output_log.h).
  std::string observers = "live";
  double match_timeout = 15.0;    // s: bounded wait for every peer before step 0
  double input_timeout = 5.0;     // s: a sample missing this long ends the run, naming its producer
  // s: DDS participant lease (a crashed peer is noticed after this); 0: the
  // input timeout. Shorter than the input timeout, a stalled (not dead) peer
  // would be declared lost before its late sample could arrive.
  double lease_duration = 0.0;
  int64_t lookahead = 16;         // steps a process may run ahead of the slowest peer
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

// A machine of a multi-host run; components are placed on hosts by name.
struct HostSpec {
  std::string name;
  std::string address;  // IPv4 the host's processes bind to and are reached at
};

struct ComponentSpec {
  std::string name;
  std::string type;
  std::string host;     // name of a HostSpec
  std::string process;  // distributed runs: the process it runs in (default: its own, named after it)
  int64_t every = 1;
  std::map<std::string, std::string> remap;  // port name -> topic
  RealtimePolicy realtime;                   // used in mode: realtime
  std::shared_ptr<ParamsBase> params;
  ConfigLocation where;
};

struct Deployment {
  std::string file;
  std::string name;
  std::string description;
  int64_t seed = 1;
  double period = 0.001;    // base period [s]
  double duration = 30.0;   // simulated time [s]
  std::string mode = "lockstep";
  std::string transport = "local";
  DdsSettings dds;
  std::vector<HostSpec> hosts;  // at least one ("localhost", 127.0.0.1 by default)
  std::vector<ComponentSpec> components;
  std::vector<FaultSpec> faults;  // `faults:`, in declaration order (runtime/faults.h)

  // Derived at load.
  int64_t period_ns = 0;
  int64_t steps = 0;
  std::string resolved_yaml;  // every value, defaults included; loads back to the same deployment
  uint64_t hash = 0;          // FNV-1a 64 of resolved_yaml: in every sample header
  // What is simulated, and nothing of how or where: seed, period, duration,
  // mode, the components (type, rate, wiring, parameters, real-time policy),
  // not the name, description, transport, dds settings, hosts or placement.
  // Campaigns key their runs by its hash; the same scenario has the same one
  // in one process and over DDS.
  std::string scenario_text;    // canonical "path=value" lines
  uint64_t scenario_hash = 0;  // FNV-1a 64 of scenario_text
  uint64_t run_id = 0;         // from hash and seed: the same run has the same id

  const ComponentSpec* find(const std::string& component) const;
  const HostSpec* find_host(const std::string& host) const;
  // Index of a component in `components`; -1 if absent.
  int index_of(const std::string& component) const;
  // Process names in order of first appearance; a process's index is its DDS participant id.
  std::vector<std::string> processes() const;
  int process_index(const std::string& process) const;
  std::vector<const ComponentSpec*> members(const std::string& process) const;
};

// `overrides` are applied to the file's YAML tree before it is parsed
// (runtime/overrides.h): errors in them name the override.
Deployment load_deployment(const std::string& path, const ComponentRegistry& registry,
                           const Overrides& overrides = {});
Deployment parse_deployment(const std::string& yaml_text, const std::string& file_label,
                            const ComponentRegistry& registry, const Overrides& overrides = {});

// Seed of one component: independent streams per component name.
uint64_t component_seed(const Deployment& d, const std::string& component);

}  // namespace sbw
