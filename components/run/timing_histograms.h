#pragma once
// The distributions behind a real-time run's percentiles, for plots
// (scripts/plot_timing.py): per component, how many steps took how long to
// compute and how old their oldest input was, in 1-us bins. Written by each
// process of a launch as processes/<process>.timing.csv and by `sbw run` as
// timing.csv:
//
//   component,quantity,us,count        quantity: compute | input_age
//   plant,compute,3,5120               5120 steps took [3, 4) us
//
// Only non-empty bins; a few thousand lines where the raw values of a
// minute would be millions.

#include <map>
#include <string>

#include "runtime/realtime.h"

namespace sbw {

// Throws std::runtime_error naming the file on a write error.
void write_timing_histograms(const std::string& path, const std::map<std::string, ComponentTiming>& timing);

}  // namespace sbw
