#pragma once
// Checks that span components: parameters that two components must agree on.

#include "runtime/deployment.h"

namespace sbw {

// Throws ConfigError when the controller's observer_gains differ from the
// observer's gains, or its design order from the observer's state count.
void check_consistency(const Deployment& d);

}  // namespace sbw
