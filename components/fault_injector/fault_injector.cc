#include "fault_injector/fault_injector.h"

#include <fmt/format.h>

#include <algorithm>

namespace sbw {

void FaultInjectorComponent::Params::validate(const ConfigLocation& where) const {
  for (std::size_t i = 0; i < windows.size(); ++i) {
    const fault::Window& w = windows[i];
    if (!(w.end > w.start))
      throw_config_error(where, fmt::format("windows[{}]: end ({}) must be after start ({})", i, w.end, w.start));
    if (!(w.eta > 0)) throw_config_error(where, fmt::format("windows[{}]: eta must be > 0", i));
    for (std::size_t j = 0; j < i; ++j)
      if (w.start < windows[j].end && windows[j].start < w.end)
        throw_config_error(where, fmt::format("windows[{}] overlaps windows[{}]", i, j));
  }
  if (intermittent.t_star > 0 && !(intermittent.eta > 0))
    throw_config_error(where, "intermittent.eta must be > 0");
  if (intermittent.t_star > 0 && !windows.empty())
    throw_config_error(where, "use either 'windows' or 'intermittent', not both");
}

FaultInjectorComponent::FaultInjectorComponent(std::string name, const Params& params, const BuildContext& ctx)
    : Component(std::move(name)),
      schedule_(params.windows, params.intermittent),
      period_ns_(ctx.period_ns) {}

StepStatus FaultInjectorComponent::step(const StepContext& ctx) {
  const fault::ActiveFault f = schedule_.at(ctx.step * period_ns_);
  const double u_m = command_.get().u_m();
  msg::Actuation& a = out_.sample();
  a.u(f.eta * u_m + f.u_k);
  a.eta(f.eta);
  a.u_k(f.u_k);
  return StepStatus::ok();
}

}  // namespace sbw
