#include "dds/middleware.h"

#include <stdexcept>

#include "dds/cyclonedds_middleware.h"
#include "dds/fastdds_middleware.h"

namespace sbw {

std::unique_ptr<Middleware> create_middleware(const DdsSettings& settings, const ProcessPlan& plan) {
  const std::string& implementation = settings.implementation_of(plan.self);
  if (implementation == "cyclonedds") return create_cyclonedds_middleware(settings, plan);
  if (implementation == "fastdds") return create_fastdds_middleware(settings, plan);
  throw std::runtime_error("unknown DDS implementation '" + implementation + "' (fastdds, cyclonedds)");
}

}  // namespace sbw
