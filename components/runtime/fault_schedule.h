#pragma once
// When a fault is active, in logical time (integer steps): the schedule of a
// `faults:` entry. Exactly one form:
//   once:     {start, duration}          active on [start, start + duration); no duration: to the end
//   periodic: {period, duty, phase}      active when (k - phase) mod period < duty period
//                                        (the paper's intermittent fault: period 10 s, duty 0.5, phase 5 s)
//   random:   {rate, mean_duration, start, end}
//                                        seeded Poisson onsets (rate per second) on [start, end),
//                                        exponential durations with that mean (at least one step)
//   ramp:     {start, duration, hold}    active from start; its level rises linearly from 0 to 1
//                                        over `duration`, then stays 1 for `plateau` (default: to the end)
// Times are given in seconds and must be whole numbers of base periods; the
// schedule is then evaluated on integer steps, the same on every host.

#include <cstdint>
#include <string>
#include <vector>

#include "runtime/config.h"

namespace sbw {

struct ScheduleSpec {
  struct Once {
    double start = 0;
    double duration = -1;  // < 0: to the end of the run
    template <class V>
    void visit(V& v) {
      v("start", start, non_negative());
      v("duration", duration);
    }
  };
  struct Periodic {
    double period = 0;
    double duty = 0.5;
    double phase = 0;
    template <class V>
    void visit(V& v) {
      v("period", period, positive());
      v("duty", duty, between(0.0, 1.0));
      v("phase", phase);
    }
  };
  struct Random {
    double rate = 0;           // onsets per second
    double mean_duration = 0;  // [s]
    double start = 0;
    double end = -1;  // < 0: the end of the run
    template <class V>
    void visit(V& v) {
      v("rate", rate, positive());
      v("mean_duration", mean_duration, positive());
      v("start", start, non_negative());
      v("end", end);
    }
  };
  struct Ramp {
    double start = 0;
    double duration = 0;
    double plateau = -1;  // < 0: to the end of the run
    template <class V>
    void visit(V& v) {
      v("start", start, non_negative());
      v("duration", duration, positive());
      v("plateau", plateau);
    }
  };
  enum class Form { kOnce, kPeriodic, kRandom, kRamp } form = Form::kOnce;
  Once once;
  Periodic periodic;
  Random random;
  Ramp ramp;

  // Reads `schedule:` (a mapping with exactly one of the forms); throws ConfigError.
  static ScheduleSpec parse(const YAML::Node& node, const ConfigLocation& where);
  // Writes it back (resolved deployment, scenario identity).
  void write(ParamWriter& w) const;
};

class FaultSchedule {
 public:
  // Converts to steps and checks the schedule against the run (whole steps,
  // inside the run); `seed` drives the random form. Throws ConfigError at `where`.
  FaultSchedule(const ScheduleSpec& spec, int64_t period_ns, int64_t steps, uint64_t seed, const ConfigLocation& where);

  bool active(int64_t k) const;
  // Whether it is active at some step of [from, to].
  bool active_within(int64_t from, int64_t to) const;
  // 0 when inactive; in (0, 1] when active (a ramp rises from its start; 1 otherwise).
  double level(int64_t k) const {
    // Every consumer of a faulty topic asks for the same step: the last answer is kept.
    return k == cached_step_ ? cached_level_ : compute_level(k);
  }
  // The first step of the active window that holds `k` (k itself if inactive).
  int64_t onset(int64_t k) const;
  bool is_ramp() const { return ramp_; }
  // Steps 0 .. steps-1 on which it is active.
  int64_t active_steps() const;

 private:
  struct Window {
    int64_t begin, end;  // [begin, end) in steps
  };
  const Window* window_at(int64_t k) const;
  double compute_level(int64_t k) const;

  int64_t steps_;
  bool periodic_ = false;
  int64_t period_ = 0, on_ = 0, phase_ = 0;  // periodic, in steps
  std::vector<Window> windows_;              // once, random, ramp: sorted, disjoint
  bool ramp_ = false;
  int64_t ramp_steps_ = 0;  // ramp: steps from 0 to full level
  // The last level() asked for (a process steps its components on one thread).
  mutable int64_t cached_step_ = -1;
  mutable double cached_level_ = 0;
};

}  // namespace sbw
