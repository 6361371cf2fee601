#include "builtin/observer_agreement.h"

#include <fmt/format.h>

#include "controller/ppc_backstepping_controller.h"
#include "observer/fuzzy_observer.h"

namespace sbw {
namespace {

template <class P>
const P* params_of(const ComponentSpec& spec) {
  auto* typed = dynamic_cast<const TypedParams<P>*>(spec.params.get());
  return typed ? &typed->value : nullptr;
}

}  // namespace

void check_observer_agreement(const Deployment& d) {
  const ComponentSpec* observer = nullptr;
  for (const ComponentSpec& c : d.components)
    if (params_of<FuzzyObserverComponent::Params>(c)) observer = &c;
  if (observer == nullptr) return;
  const auto& obs = *params_of<FuzzyObserverComponent::Params>(*observer);
  for (const ComponentSpec& c : d.components) {
    const auto* ctl = params_of<PpcBacksteppingController::Params>(c);
    if (ctl == nullptr) continue;
    ConfigLocation at = c.where;
    at.path += ".params";
    if (ctl->order() != static_cast<std::size_t>(obs.states))
      throw_config_error(at, fmt::format("design '{}' needs a {}-state observer, but '{}' has states: {}",
                                         name_of(ctl->design), ctl->order(), observer->name, obs.states));
    if (ctl->observer_gains != obs.gains)
      throw_config_error(at,
                         fmt::format("observer_gains [{}] must equal the gains [{}] of observer '{}'",
                                     fmt::join(ctl->observer_gains, ", "), fmt::join(obs.gains, ", "), observer->name));
    if (ctl->h_bar != obs.h_bar)
      throw_config_error(
          at, fmt::format("h_bar {} must equal h_bar {} of observer '{}'", ctl->h_bar, obs.h_bar, observer->name));
  }
}

}  // namespace sbw
