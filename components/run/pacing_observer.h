#pragma once
// A lockstep run paced to the wall clock: after step k the loop waits until
// (k + 1) periods / rate have passed since step 0 began. A lockstep run goes
// as fast as it can (a 30 s scenario in 50 ms); one that a live view watches
// (`--live`) goes at `rate` times real time so that a viewer sees it move
// (`--live-rate`, 1 by default). The bits are those of an unpaced run: only
// when a step runs changes, not what it computes.

#include <chrono>
#include <cstdint>
#include <thread>

#include "runtime/run_observer.h"

namespace sbw {

class PacingObserver final : public RunObserver {
 public:
  PacingObserver(int64_t period_ns, double rate) : period_ns_(period_ns), rate_(rate) {}
  void run_started(int64_t) override { start_ = std::chrono::steady_clock::now(); }
  void step_complete(int64_t step) override {
    const double ns = static_cast<double>((step + 1) * period_ns_) / rate_;
    std::this_thread::sleep_until(start_ + std::chrono::nanoseconds(static_cast<int64_t>(ns)));
  }

 private:
  const int64_t period_ns_;
  const double rate_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace sbw
