#pragma once
// Timing faults (real-time mode), on a component's steps:
//   overrun   the step takes `extra` seconds longer (busy), times the schedule's level:
//             past the deadline it is an overrun, counted and handled by the
//             component's overrun policy
//   skip      the component does not run the step: nothing is computed or
//             published; its readers hold the last sample

#include <cmath>

#include "runtime/config.h"
#include "runtime/faults.h"

namespace sbw::faults {

class TimingOverrun final : public TimingEffect {
 public:
  struct Params {
    double extra = 0.002;  // [s]
    template <class V>
    void visit(V& v) {
      v("extra", extra, positive());
    }
  };
  TimingOverrun(const Params& p, const FaultSchedule& s) : p_(p), s_(s) {}
  int64_t extra_ns(int64_t step) const override { return std::llround(s_.level(step) * p_.extra * 1e9); }

 private:
  Params p_;
  const FaultSchedule& s_;
};

class TimingSkip final : public TimingEffect {
 public:
  struct Params {
    template <class V>
    void visit(V&) {}
  };
  TimingSkip(const Params&, const FaultSchedule& s) : s_(s) {}
  bool skip(int64_t step) const override { return s_.active(step); }

 private:
  const FaultSchedule& s_;
};

}  // namespace sbw::faults
