#pragma once
// Progress output of a run: calls progress(steps_done, steps_total) about
// every 10 % of the run, from the executor's observer hook.

#include <algorithm>
#include <functional>

#include "runtime/run_observer.h"

namespace sbw {

class ProgressObserver final : public RunObserver {
 public:
  explicit ProgressObserver(std::function<void(int64_t, int64_t)> progress) : progress_(std::move(progress)) {}
  void run_started(int64_t steps) override {
    total_ = steps;
    every_ = std::max<int64_t>(1, steps / 10);
  }
  void step_complete(int64_t step) override {
    if (progress_ && (step + 1) % every_ == 0) progress_(step + 1, total_);
  }

 private:
  std::function<void(int64_t, int64_t)> progress_;
  int64_t total_ = 0, every_ = 1;
};

}  // namespace sbw
