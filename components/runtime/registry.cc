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

void ComponentRegistry::add_fault_kind(FaultKindType kind) {
  std::string key = kind.kind;
  if (!fault_kinds_.emplace(key, std::move(kind)).second) throw std::logic_error("fault kind registered twice: " + key);
}

const FaultKindType* ComponentRegistry::find_fault_kind(const std::string& kind) const {
  auto it = fault_kinds_.find(kind);
  return it == fault_kinds_.end() ? nullptr : &it->second;
}

std::vector<std::string> ComponentRegistry::fault_kind_names() const {
  std::vector<std::string> out;
  for (const auto& [name, k] : fault_kinds_) out.push_back(name);
  return out;
}

std::vector<std::string> ComponentRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& [name, t] : types_) out.push_back(name);
  return out;
}

}  // namespace sbw
