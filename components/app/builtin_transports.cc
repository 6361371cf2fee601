// The one place where built-in transport types are registered.
#include "dds/dds_transport.h"
#include "runtime/local_transport.h"
#include "runtime/transport_registry.h"

namespace sbw {

const TransportRegistry& builtin_transports() {
  static const TransportRegistry registry = [] {
    TransportRegistry r;
    TransportType local;
    local.name = "local";
    local.summary = "in-process queues: every component in one process (sbw run)";
    local.connects_processes = false;
    local.create = [](const Deployment&, const ProcessPlan&) -> std::unique_ptr<Transport> {
      return std::make_unique<LocalTransport>();
    };
    r.add(local);
    r.add(dds_transport_type());
    return r;
  }();
  return registry;
}

}  // namespace sbw
