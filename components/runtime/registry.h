#pragma once
// Component types by name: how to read their parameters from a deployment
// file, how to write them back resolved, and how to build one. Adding a
// component type is one class with a Params struct and one register call in
// components/builtin_components.cc.

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "runtime/component.h"
#include "runtime/config.h"

namespace sbw {

struct Deployment;

class ParamsBase {
 public:
  virtual ~ParamsBase() = default;
  virtual void write(ParamWriter& w) const = 0;
};

template <class P>
class TypedParams final : public ParamsBase {
 public:
  P value{};
  void write(ParamWriter& w) const override { const_cast<P&>(value).visit(w); }
};

// A topic some component of the deployment publishes.
struct PublishedTopic {
  std::string topic;
  const TopicType* type = nullptr;
  std::string producer;  // component name
};

// What a component may know about the run it is built for.
struct BuildContext {
  uint64_t seed = 0;        // this component's own seed, derived from the deployment seed and its name
  int64_t period_ns = 0;    // base period
  int64_t every = 1;
  int64_t steps = 0;        // steps in the run
  std::string out_dir;      // where file-writing components write ("" = no files)
  // Every topic the deployment's components publish, in declaration order
  // (for components that read "all topics", the recorder). Not known yet
  // (topics_known false) while the deployment's outputs are being collected.
  std::vector<PublishedTopic> topics;
  bool topics_known = false;
  ConfigLocation where;     // the component's params, for errors found at build time
};

template <class P, class = void>
struct has_validate : std::false_type {};
template <class P>
struct has_validate<P, std::void_t<decltype(std::declval<const P&>().validate(std::declval<const ConfigLocation&>()))>>
    : std::true_type {};

struct ComponentType {
  std::string type;
  std::string summary;
  std::function<std::shared_ptr<ParamsBase>(ParamReader&)> parse;
  std::function<std::unique_ptr<Component>(const std::string& name, const ParamsBase&, const BuildContext&)> create;
};

class ComponentRegistry {
 public:
  void add(ComponentType type);
  const ComponentType* find(const std::string& type) const;
  std::vector<std::string> names() const;

  // A check across components (parameters two components must agree on),
  // run on every deployment before its components are built; throws ConfigError.
  using DeploymentCheck = std::function<void(const Deployment&)>;
  void add_check(DeploymentCheck check) { checks_.push_back(std::move(check)); }
  void check(const Deployment& d) const {
    for (const DeploymentCheck& c : checks_) c(d);
  }

  // C has `struct Params` (with visit, optionally validate(const ConfigLocation&))
  // and a constructor C(name, const Params&, const BuildContext&).
  template <class C>
  void add(const std::string& type, const std::string& summary) {
    using P = typename C::Params;
    add(ComponentType{
        type, summary,
        [](ParamReader& reader) -> std::shared_ptr<ParamsBase> {
          auto params = std::make_shared<TypedParams<P>>();
          params->value.visit(reader);
          reader.finish();
          if constexpr (has_validate<P>::value) params->value.validate(reader.where());
          return params;
        },
        [](const std::string& name, const ParamsBase& params, const BuildContext& ctx) -> std::unique_ptr<Component> {
          return std::make_unique<C>(name, static_cast<const TypedParams<P>&>(params).value, ctx);
        }});
  }

 private:
  std::map<std::string, ComponentType> types_;
  std::vector<DeploymentCheck> checks_;
};

// The registry with every built-in component type (components/builtin_components.cc).
const ComponentRegistry& builtin_components();

}  // namespace sbw
