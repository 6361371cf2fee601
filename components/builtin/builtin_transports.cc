// The one place where built-in transport types are registered.
#include "builtin/builtin.h"
#include "dds/dds_transport.h"
#include "runtime/local_transport.h"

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
    TransportType dds;
    dds.name = "dds";
    dds.summary =
        "DDS (Fast DDS, or Cyclone DDS: dds.implementation): one process per component (or process group), "
        "on one host or several";
    dds.connects_processes = true;
    dds.create = [](const Deployment& d, const ProcessPlan& plan) -> std::unique_ptr<Transport> {
      return std::make_unique<DdsTransport>(d.dds, plan);
    };
    dds.cleanup = [](const Deployment& d, bool whole_run) { clean_up_after_run(d.dds, d.processes(), whole_run); };
    r.add(dds);
    return r;
  }();
  return registry;
}

}  // namespace sbw
