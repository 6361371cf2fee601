#pragma once
// Times for people: reports and messages give a step's time as the nearest
// whole nanosecond, so that step 15000 of 1 ms reads 15, not
// 15.000000000000002 (1e-9 has no exact double, k * period_ns * 1e-9 rounds
// twice). The components' own StepContext::time is left as it is: changing
// it would change every recording's bits.

#include <cmath>
#include <cstdint>

namespace sbw {

// Whole nanoseconds as seconds, correctly rounded (division by an exact 1e9).
inline double seconds_of_ns(int64_t ns) { return static_cast<double>(ns) / 1e9; }

// A time in seconds as the nearest whole nanosecond.
inline double round_to_ns(double seconds) { return std::round(seconds * 1e9) / 1e9; }

}  // namespace sbw
