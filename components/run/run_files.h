#pragma once
// The names of the files in a run's output directory, in one place
// (docs/deployment-format.md, "Output files"). `sbw run` writes the first
// group; `sbw launch` adds the processes' files under processes/ and the
// host's timeline.

#include <string>

namespace sbw {

inline constexpr const char* kResolvedDeploymentFile = "deployment.resolved.yaml";
inline constexpr const char* kSummaryFile = "summary.json";
inline constexpr const char* kRunningMarker = "RUNNING";   // while the run goes, or after it was killed
inline constexpr const char* kTimingFile = "timing.csv";   // real time: the timing distributions
inline constexpr const char* kMissLogFile = "misses.csv";  // real time: when the run missed

// sbw launch
inline constexpr const char* kProcessDir = "processes";
inline constexpr const char* kHostCpuTimelineFile = "host_cpu.csv";  // real time: the host second by second
inline constexpr const char* kWakeupProbeFile = "wakeup_probe.csv";  // --wakeup-probe: its late wake-ups
inline constexpr const char* kPauseClockFile = "pause_clock";        // in processes/: the shared release shift

// DIR/processes/PROCESS.SUFFIX: a process's result (".json"), live status
// (".status"), timing (".timing.csv"), miss log (".misses.csv") or the log
// of what after-run processes read (".outputs.mcap").
inline std::string process_file(const std::string& out_dir, const std::string& process, const char* suffix) {
  return out_dir + "/" + kProcessDir + "/" + process + suffix;
}

}  // namespace sbw
