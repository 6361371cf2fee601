#pragma once
// Component types by name: how to read their parameters from a deployment
// file, how to write them back resolved, and how to build one. Adding a
// component type is one class with a Params struct and one register call
// (components/builtin/builtin_components.cc for the built-in ones).

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "runtime/component.h"
#include "runtime/config.h"
#include "runtime/faults.h"

namespace sbw {

struct Deployment;
class FaultSet;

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
  uint64_t seed = 0;      // this component's own seed, derived from the deployment seed and its name
  int64_t period_ns = 0;  // base period
  int64_t every = 1;
  int64_t steps = 0;    // steps in the run
  std::string out_dir;  // where file-writing components write ("" = no files)
  // Files the caller hands to this run, by role (not part of the deployment,
  // nor of its identity): "golden" (a golden trajectory to compare with),
  // "save_trajectory" (where to write this run's). run_metrics reads them.
  std::map<std::string, std::string> files;
  // Every topic the other components publish, in declaration order: for a
  // component type that reads every topic (ComponentType::reads_every_topic,
  // the recorder), which is built after them; empty for the others.
  std::vector<PublishedTopic> topics;
  ConfigLocation where;  // the component's params, for errors found at build time
  // The deployment's faults: a fault injector applies the actuator faults on
  // its output, the plant the environment faults on it (runtime/fault_set.h).
  std::shared_ptr<const FaultSet> faults;
  std::string name;                          // the component's name
  std::map<std::string, std::string> remap;  // port -> topic, from the deployment
  // The topic a port will read or write: its name unless remapped.
  std::string topic_of(const std::string& port) const {
    auto it = remap.find(port);
    return it == remap.end() ? port : it->second;
  }
};

// A component class that declares `static constexpr bool kReadsEveryTopic = true`
// reads the topics the others publish (ComponentType::reads_every_topic).
template <class C, class = void>
struct reads_every_topic : std::false_type {};
template <class C>
struct reads_every_topic<C, std::void_t<decltype(C::kReadsEveryTopic)>> : std::bool_constant<C::kReadsEveryTopic> {};

template <class P, class = void>
struct has_validate : std::false_type {};
template <class P>
struct has_validate<P, std::void_t<decltype(std::declval<const P&>().validate(std::declval<const ConfigLocation&>()))>>
    : std::true_type {};

// An observer only records or measures the run (the recorder, run_metrics):
// sensor and communication faults leave its inputs alone by default.
enum class ComponentRole { kLoop, kObserver };

struct ComponentType {
  std::string type;
  std::string summary;
  ComponentRole role = ComponentRole::kLoop;
  // Its inputs are the topics the other components publish (the recorder's
  // "all topics"): it is built after them, with BuildContext::topics.
  bool reads_every_topic = false;
  std::function<std::shared_ptr<ParamsBase>(ParamReader&)> parse;
  std::function<std::unique_ptr<Component>(const std::string& name, const ParamsBase&, const BuildContext&)> create;
};

// A fault kind (runtime/faults.h): how to read its parameters and what it does.
// Exactly one factory is set, the one of its category.
struct FaultKindType {
  std::string kind;  // category.kind
  FaultCategory category = FaultCategory::kActuator;
  std::string summary;
  std::function<std::shared_ptr<ParamsBase>(ParamReader&)> parse;
  std::function<std::unique_ptr<ActuatorEffect>(const ParamsBase&)> actuator;
  std::function<std::unique_ptr<SampleManipulator>(const ParamsBase&, const DeliveryContext&)> delivery;
  std::function<std::unique_ptr<TimingEffect>(const ParamsBase&, const FaultSchedule&)> timing;
  std::function<std::unique_ptr<EnvironmentEffect>(const ParamsBase&)> environment;
};

class ComponentRegistry {
 public:
  void add(ComponentType type);
  const ComponentType* find(const std::string& type) const;
  std::vector<std::string> names() const;

  void add_fault_kind(FaultKindType kind);
  const FaultKindType* find_fault_kind(const std::string& kind) const;
  std::vector<std::string> fault_kind_names() const;
  // K is the effect class of one kind: it derives from the interface of its
  // category (ActuatorEffect, SampleManipulator, TimingEffect or
  // EnvironmentEffect), has `struct Params` (visit, optional validate) and is
  // constructed from (const Params&) - (const Params&, const DeliveryContext&)
  // for sensor and communication kinds, (const Params&, const FaultSchedule&) for timing.
  template <class K>
  void add_fault_kind(const std::string& kind, FaultCategory category, const std::string& summary) {
    using P = typename K::Params;
    FaultKindType t;
    t.kind = kind;
    t.category = category;
    t.summary = summary;
    t.parse = [](ParamReader& reader) -> std::shared_ptr<ParamsBase> {
      auto params = std::make_shared<TypedParams<P>>();
      params->value.visit(reader);
      reader.finish();
      if constexpr (has_validate<P>::value) params->value.validate(reader.where());
      return params;
    };
    auto params_of = [](const ParamsBase& p) -> const P& { return static_cast<const TypedParams<P>&>(p).value; };
    if constexpr (std::is_base_of_v<SampleManipulator, K>) {
      t.delivery = [params_of](const ParamsBase& p, const DeliveryContext& c) -> std::unique_ptr<SampleManipulator> {
        return std::make_unique<K>(params_of(p), c);
      };
    } else if constexpr (std::is_base_of_v<ActuatorEffect, K>) {
      t.actuator = [params_of](const ParamsBase& p) -> std::unique_ptr<ActuatorEffect> {
        return std::make_unique<K>(params_of(p));
      };
    } else if constexpr (std::is_base_of_v<TimingEffect, K>) {
      t.timing = [params_of](const ParamsBase& p, const FaultSchedule& s) -> std::unique_ptr<TimingEffect> {
        return std::make_unique<K>(params_of(p), s);
      };
    } else {
      static_assert(std::is_base_of_v<EnvironmentEffect, K>, "a fault kind derives from its category's effect");
      t.environment = [params_of](const ParamsBase& p) -> std::unique_ptr<EnvironmentEffect> {
        return std::make_unique<K>(params_of(p));
      };
    }
    add_fault_kind(std::move(t));
  }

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
  void add(const std::string& type, const std::string& summary, ComponentRole role = ComponentRole::kLoop) {
    using P = typename C::Params;
    add(ComponentType{
        type, summary, role, reads_every_topic<C>::value,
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
  std::map<std::string, FaultKindType> fault_kinds_;
  std::vector<DeploymentCheck> checks_;
};

}  // namespace sbw
