#include "fault_injector/fault_schedule.h"

#include <cmath>

namespace sbw::fault {

int64_t seconds_to_ns(double s) { return std::llround(s * 1e9); }

Schedule::Schedule(const std::vector<Window>& windows, const Intermittent& intermittent)
    : t_star_ns_(seconds_to_ns(intermittent.t_star)), eta_(intermittent.eta), u_k_(intermittent.u_k) {
  for (const Window& w : windows) windows_.push_back({seconds_to_ns(w.start), seconds_to_ns(w.end), w.eta, w.u_k});
}

ActiveFault Schedule::at(int64_t t_ns) const {
  for (const NsWindow& w : windows_)
    if (t_ns >= w.start_ns && t_ns < w.end_ns) return {w.eta, w.u_k, true};
  if (t_star_ns_ > 0 && (t_ns / t_star_ns_) % 2 == 1) return {eta_, u_k_, true};
  return {};
}

}  // namespace sbw::fault
