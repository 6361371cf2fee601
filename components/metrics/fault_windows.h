#pragma once
// Per-window figures of the faults of a run (RunMetrics::windows): while a
// fault is active, the error and funnel figures of its window; after its
// onset, how long the error takes to be back within the recovery band.

#include <cstdint>
#include <vector>

#include "runtime/fault_set.h"
#include "runtime/run_results.h"

namespace sbw {

class FaultWindows {
 public:
  FaultWindows() = default;
  FaultWindows(const FaultSet* faults, double band) : faults_(faults), band_(band) {
    if (faults_ != nullptr) trackers_.resize(faults_->faults().size());
  }

  // Step k at time t: the error e = delta_f - y_d and the funnel ratio.
  void add(int64_t k, double t, double period, double e, double ratio);
  // Every window, the open ones closed at the last step seen.
  std::vector<FaultWindowMetrics> result() const;

 private:
  struct Tracker {
    bool open = false;  // inside a window now
    FaultWindowMetrics current;
    double sum_sq = 0;
    int64_t steps = 0;
    int64_t onset = -1;         // of the last window
    int64_t last_outside = -1;  // last step with |e| > band since that onset
    std::vector<FaultWindowMetrics> done;
  };
  static void close_window(Tracker& tr, double t_end);
  static double recovery(const Tracker& tr, int64_t until, double period);

  const FaultSet* faults_ = nullptr;
  double band_ = 0;
  std::vector<Tracker> trackers_;
  int64_t last_step_ = -1;
  double last_t_ = 0, period_ = 0;
};

}  // namespace sbw
