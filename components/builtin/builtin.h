#pragma once
// The composition root: the component types, fault kinds and transports
// that come with sbw, registered in one place each (builtin_components.cc,
// builtin_transports.cc). Everything above this room - the sbw program, the
// tests - gets the registries here; nothing below it knows them.

#include "deployment/transport_registry.h"
#include "runtime/registry.h"

namespace sbw {

// Every built-in component type and fault kind.
const ComponentRegistry& builtin_components();
// The built-in transports: local (one process) and dds.
const TransportRegistry& builtin_transports();

}  // namespace sbw
