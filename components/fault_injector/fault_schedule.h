#pragma once
// When the intermittent actuator fault (eq. 6-7) is active, in exact integer
// nanoseconds so that window edges fall on the same step on every host.

#include <cstdint>
#include <vector>

#include "runtime/config.h"

namespace sbw::fault {

// One fault window [start, end) with its effectiveness and bias.
struct Window {
  double start = 0;  // [s]
  double end = 0;    // [s]
  double eta = 1.0;  // 0 < eta <= 1
  double u_k = 0.0;  // [N m]

  template <class V>
  void visit(V& v) {
    v("start", start, non_negative());
    v("end", end, positive());
    v("eta", eta, between(0.0, 1.0));
    v("u_k", u_k);
  }
};

// The paper's pattern: faulty on [k T*, (k+1) T*) for k = 1, 3, 5, ...
struct Intermittent {
  double t_star = 0;  // T* [s]; 0 = off
  double eta = 0.8;
  double u_k = 5.0;

  template <class V>
  void visit(V& v) {
    v("t_star", t_star, non_negative());
    v("eta", eta, between(0.0, 1.0));
    v("u_k", u_k);
  }
};

struct ActiveFault {
  double eta = 1.0;
  double u_k = 0.0;
  bool active = false;
};

class Schedule {
 public:
  Schedule(const std::vector<Window>& windows, const Intermittent& intermittent);
  ActiveFault at(int64_t t_ns) const;

 private:
  struct NsWindow {
    int64_t start_ns, end_ns;
    double eta, u_k;
  };
  std::vector<NsWindow> windows_;
  int64_t t_star_ns_ = 0;
  double eta_ = 1.0, u_k_ = 0.0;
};

int64_t seconds_to_ns(double s);

}  // namespace sbw::fault
