#include "app/graph_builder.h"

#include <fmt/format.h>

#include <set>

namespace sbw {
namespace {

std::vector<ScheduledComponent> build_once(const Deployment& d, const ComponentRegistry& registry,
                                           const std::string& out_dir, const std::vector<PublishedTopic>* topics,
                                           const std::string& only_process,
                                           const std::shared_ptr<const FaultSet>& faults,
                                           const std::map<std::string, std::string>& files) {
  std::vector<ScheduledComponent> out;
  for (const ComponentSpec& spec : d.components) {
    if (!only_process.empty() && spec.process != only_process) continue;
    const ComponentType* type = registry.find(spec.type);
    BuildContext ctx;
    ctx.seed = component_seed(d, spec.name);
    ctx.period_ns = d.period_ns;
    ctx.every = spec.every;
    ctx.steps = d.steps;
    ctx.out_dir = out_dir;
    ctx.topics_known = topics != nullptr;
    if (topics != nullptr) ctx.topics = *topics;
    ctx.where = spec.where;
    ctx.where.path += ".params";
    ctx.name = spec.name;
    ctx.remap = spec.remap;
    ctx.faults = faults;
    ctx.files = files;
    std::unique_ptr<Component> c = type->create(spec.name, *spec.params, ctx);
    for (const auto& [port, topic] : spec.remap) {
      bool found = false;
      for (InputPortBase* in : c->inputs())
        if (in->name() == port) in->set_topic(topic), found = true;
      for (OutputPortBase* o : c->outputs())
        if (o->name() == port) o->set_topic(topic), found = true;
      if (!found) {
        std::vector<std::string> ports;
        for (InputPortBase* in : c->inputs()) ports.push_back(in->name());
        for (OutputPortBase* o : c->outputs()) ports.push_back(o->name());
        ConfigLocation at = spec.where;
        at.path += ".remap." + port;
        throw_config_error(at, fmt::format("component type '{}' has no port '{}' (ports: {})", spec.type, port,
                                           fmt::join(ports, ", ")));
      }
    }
    out.push_back(ScheduledComponent{std::move(c), spec.every});
  }
  return out;
}
bool is_observer(const Deployment& d, const ComponentRegistry& registry, const std::string& component) {
  const ComponentSpec* spec = d.find(component);
  const ComponentType* type = spec != nullptr ? registry.find(spec->type) : nullptr;
  return type != nullptr && type->role == ComponentRole::kObserver;
}

}  // namespace

std::vector<ScheduledComponent> build_components(const Deployment& d, const ComponentRegistry& registry,
                                                 const std::string& out_dir, const std::string& only_process,
                                                 std::shared_ptr<const FaultSet>* faults_out,
                                                 const std::map<std::string, std::string>& files) {
  registry.check(d);
  // First the outputs of every component, then the components for real,
  // knowing every topic (a recorder of "all topics" needs the list) and the faults.
  std::vector<PublishedTopic> topics;
  for (const ScheduledComponent& sc : build_once(d, registry, "", nullptr, "", nullptr, {}))
    for (const OutputPortBase* o : sc.component->outputs())
      topics.push_back(PublishedTopic{o->topic(), &o->type(), sc.component->name()});
  auto faults = std::make_shared<const FaultSet>(d, registry, topics);
  std::vector<ScheduledComponent> built = build_once(d, registry, out_dir, &topics, only_process, faults, files);
  if (only_process.empty()) {
    // Every fault must act somewhere: sensor and communication faults on some consumer's input.
    std::set<std::string> delivered;
    for (const ScheduledComponent& sc : built)
      for (const InputPortBase* in : sc.component->inputs())
        for (const FaultInstance* f : faults->deliveries(in->topic(), sc.component->name(),
                                                         is_observer(d, registry, sc.component->name())))
          delivered.insert(f->name());
    faults->check_applied(delivered);
  }
  if (faults_out != nullptr) *faults_out = faults;
  return built;
}

RunGraph::RunGraph(const Deployment& d, const ComponentRegistry& registry, Transport& transport,
                   const std::string& out_dir, const std::string& only_process,
                   const std::map<std::string, RemoteProducer>& remote, const std::map<std::string, std::string>& files) {
  std::vector<ScheduledComponent> built = build_components(d, registry, out_dir, only_process, &faults_, files);
  // Which inputs the sensor and communication faults act on, before the components move into the executor.
  struct Delivery {
    std::string component, port;
    const FaultInstance* fault;
    const TopicType* type;
  };
  std::vector<Delivery> deliveries;
  for (const ScheduledComponent& sc : built) {
    const std::string& name = sc.component->name();
    for (const InputPortBase* in : sc.component->inputs())
      for (const FaultInstance* f : faults_->deliveries(in->topic(), name, is_observer(d, registry, name)))
        deliveries.push_back({name, in->name(), f, &in->type()});
  }
  std::set<std::string> mine;
  for (const ScheduledComponent& sc : built) mine.insert(sc.component->name());
  executor_ = std::make_unique<Executor>(std::move(built), transport, RunIdentity{d.run_id, d.hash, d.period_ns}, remote);
  for (const Delivery& x : deliveries)
    executor_->attach_delivery_fault(x.component, x.port, x.fault->name(), faults_->manipulator(*x.fault, *x.type));
  for (const FaultInstance& f : faults_->faults())
    if (f.category() == FaultCategory::kTiming && mine.count(f.spec->target))
      executor_->attach_timing_fault(f.spec->target, f.kind->timing(*f.spec->params, f.schedule));
}

RunResults RunGraph::results() const {
  RunResults r = executor_->results();
  const std::map<std::string, int64_t> events = executor_->fault_events();
  for (const FaultInstance& f : faults_->faults()) {
    FaultReport& report = r.faults[f.name()];
    report.kind = f.spec->kind;
    report.target = f.spec->target;
    report.active_steps = f.schedule.active_steps();
    auto it = events.find(f.name());
    report.delivery_events = it == events.end() ? 0 : it->second;
  }
  return r;
}

}  // namespace sbw
