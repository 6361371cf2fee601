#include "deployment/transport_registry.h"

#include <fmt/format.h>

#include <stdexcept>

namespace sbw {

void TransportRegistry::add(TransportType type) {
  std::string key = type.name;
  if (!types_.emplace(key, std::move(type)).second) throw std::logic_error("transport registered twice: " + key);
}

const TransportType* TransportRegistry::find(const std::string& name) const {
  auto it = types_.find(name);
  return it == types_.end() ? nullptr : &it->second;
}

std::vector<std::string> TransportRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& [name, t] : types_) out.push_back(name);
  return out;
}

const TransportType& TransportRegistry::of(const Deployment& d) const {
  const TransportType* t = find(d.transport);
  if (t == nullptr)
    throw ConfigError(fmt::format("{}: transport: unknown transport '{}' (known: {})", d.file, d.transport,
                                  fmt::join(names(), ", ")));
  return *t;
}

}  // namespace sbw
