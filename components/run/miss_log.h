#pragma once
// When a real-time run missed, step by step: per component, the runs of
// consecutive steps that were deadline misses (an input needed for the step
// was late) or overruns (the step finished after its deadline), with the
// release time of each run's first step on the host's CLOCK_MONOTONIC - the
// clock of the wake-up probe's wakeup_probe.csv (host/wakeup_probe.h), so
// scripts/attribute_misses.py can tell which misses fell where the machine
// itself woke a thread late. Written by each process of a launch as
// processes/<process>.misses.csv and by `sbw run` as misses.csv:
//
//   component,kind,first_step,steps,first_release_ns
//   plant,steps,0,60000,8811142345678901        the steps it ran, step 0 released then
//   plant,deadline_miss,1203,3,8812345678901    steps 1203-1205 missed, 1203 released then
//   plant,overrun,1204,1,8812346678901
//   plant,release_shift,3000,46,8814392345678901 from step 3000 on, releases 46 periods
//                                                later (a pause, realtime.pause_after_us)
//
// Step first_step + i was released at first_release_ns + i x period (a run
// of misses is cut where the releases moved). A
// component of a longer period (`every`) ran `steps` steps over a span that
// many times longer.

#include <chrono>
#include <cstdint>
#include <map>
#include <string>

#include "runtime/realtime.h"

namespace sbw {

// `start`: the release of step 0 (RealtimeOptions::start). Throws
// std::runtime_error naming the file on a write error.
void write_miss_log(const std::string& path, const std::map<std::string, ComponentTiming>& timing,
                    std::chrono::steady_clock::time_point start, int64_t period_ns);

}  // namespace sbw
