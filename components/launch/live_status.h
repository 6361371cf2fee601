#pragma once
// The live status of a real-time run: each process writes, about once a
// second, `processes/<process>.status` in the run's directory (step, deadline
// misses so far, worst input age since the start); the launcher reads them
// and prints one status line for the run (LiveStatusPrinter). The last
// status, written when the run ends, holds the final figures.
//
// The writer is a run observer on the loop thread: it only copies a few
// numbers there; a thread of its own writes the file, so the loop never
// waits for the file system.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "host/host_cpu.h"
#include "runtime/realtime.h"
#include "runtime/run_observer.h"

namespace sbw {

struct ProcessStatus {
  int64_t step = -1;  // last step completed
  int64_t steps = 0;  // of the run
  int64_t deadline_misses = 0;
  double worst_input_age_us = 0;
  std::string worst_component;  // whose input was that old
};

class LiveStatusWriter final : public RunObserver {
 public:
  // `timing` is the map the executor fills (read on the loop thread only).
  LiveStatusWriter(std::string path, const std::map<std::string, ComponentTiming>& timing);
  ~LiveStatusWriter() override;
  LiveStatusWriter(const LiveStatusWriter&) = delete;
  LiveStatusWriter& operator=(const LiveStatusWriter&) = delete;

  void run_started(int64_t steps) override { status_.steps = steps; }
  void step_complete(int64_t step) override;
  void run_finished(const RunOutcome&) override { publish(); }  // the last status is the final one

 private:
  void publish();  // the figures now, to the writer thread
  void write_loop();

  const std::string path_;
  const std::map<std::string, ComponentTiming>& timing_;
  std::map<std::string, std::size_t> ages_seen_;  // input ages already scanned, per component
  ProcessStatus status_;
  std::chrono::steady_clock::time_point next_;
  std::mutex mutex_;
  std::condition_variable wake_;
  ProcessStatus pending_;
  bool has_pending_ = false, stopping_ = false;
  std::thread thread_;
};

// The launcher's side: one line for the whole run from every process's status
// file, and the share of this host's CPU time the hypervisor took since the
// line before (host/host_cpu.h).
class LiveStatusPrinter {
 public:
  LiveStatusPrinter(std::string processes_dir, std::vector<std::string> processes, double period_s);
  // Call often; prints when a period has passed (to stderr: in place on a
  // terminal, else a line every 5 periods).
  void tick();
  // Prints the final line (in place on a terminal, then a new line); call once after the run.
  void finish();
  // The line for the status files as they are now ("" before any exists).
  std::string line() const;
  // Every process's deadline misses so far, from the same files.
  int64_t deadline_misses() const;

 private:
  // The status of each process whose file is there and whole, in process order.
  std::vector<std::pair<std::string, ProcessStatus>> read_statuses() const;

  const std::string dir_;
  const std::vector<std::string> processes_;
  const std::chrono::steady_clock::duration period_;
  const bool terminal_;
  std::chrono::steady_clock::time_point next_;
  int ticks_ = 0;
  bool printed_in_place_ = false;
  std::optional<HostCpuTicks> cpu_at_last_line_;
};

// Reads one status file; false if it is missing or not (yet) whole.
bool read_process_status(const std::string& path, ProcessStatus& out);

}  // namespace sbw
