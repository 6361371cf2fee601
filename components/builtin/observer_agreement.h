#pragma once
// A check across components, registered with the component types: the PPC
// controller's copy of the observer gains, state count and h_bar must be
// those of the deployment's fuzzy observer (eq. 54 uses k_i e_1).

#include "deployment/deployment.h"

namespace sbw {

// Throws ConfigError when the controller's observer_gains differ from the
// observer's gains, its design order from the observer's state count, or h_bar.
void check_observer_agreement(const Deployment& d);

}  // namespace sbw
