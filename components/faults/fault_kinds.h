#pragma once
// Registers every built-in fault kind (docs/faults.md) with a registry.

#include "runtime/registry.h"

namespace sbw {

void register_fault_kinds(ComponentRegistry& registry);

}  // namespace sbw
