#pragma once
// Whether an input brought a new sample this step. When nothing new has
// arrived for a consumer - a sample lost on the network, one late for a real-
// time deadline, a communication.drop or .stale fault, a producer that runs
// less often - the transport leaves it the sample it had, and that sample's
// header step is the one seen at the previous step. A consumer that treats
// such a held sample as current computes with a value that is as many periods
// old as the gap; the observer and the controller predict instead
// (`held_inputs: predict`, docs/faults.md "Held samples").

#include <cstdint>
#include <limits>

namespace sbw {

class NewSampleWatch {
 public:
  // True at the first call and whenever `sample_step` differs from the
  // previous call's: a new sample, even if an old one (a delayed delivery).
  bool arrived(int64_t sample_step) {
    const bool is_new = sample_step != last_step_;
    last_step_ = sample_step;
    return is_new;
  }
  void reset() { last_step_ = kNone; }

 private:
  static constexpr int64_t kNone = std::numeric_limits<int64_t>::min();
  int64_t last_step_ = kNone;
};

}  // namespace sbw
