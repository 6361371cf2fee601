#include "runtime/registry.h"

#include <stdexcept>

namespace sbw {

void ComponentRegistry::add(ComponentType type) {
  std::string key = type.type;
  if (!types_.emplace(key, std::move(type)).second) throw std::logic_error("component type registered twice: " + key);
}

const ComponentType* ComponentRegistry::find(const std::string& type) const {
  auto it = types_.find(type);
  return it == types_.end() ? nullptr : &it->second;
}

std::vector<std::string> ComponentRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& [name, t] : types_) out.push_back(name);
  return out;
}

}  // namespace sbw
