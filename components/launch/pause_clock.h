#pragma once
// The shift of every release of a real-time run after its pauses
// (realtime.pause_after_us, runtime/realtime.h), shared by the run's
// processes on one host: eight bytes in a file of the run's directory,
// mapped by each process. The launcher creates it (zero) before it starts
// the processes; a component that pauses adds to it, and each process reads
// it at every release. A lock-free 64-bit atomic works across processes
// on a shared mapping.

#include <atomic>
#include <cstdint>
#include <string>

#include "run/run_files.h"

namespace sbw {

// The clock's file in the run's processes directory (sbw launch).

class PauseClock {
 public:
  // Writes a fresh clock (shift 0) at `path`, replacing one of an earlier run.
  static void create(const std::string& path);
  // Maps the clock at `path` (throws std::runtime_error naming it).
  explicit PauseClock(const std::string& path);
  ~PauseClock();
  PauseClock(const PauseClock&) = delete;
  PauseClock& operator=(const PauseClock&) = delete;

  std::atomic<int64_t>* shift_ns() const { return shift_; }

 private:
  std::atomic<int64_t>* shift_ = nullptr;
};

}  // namespace sbw
