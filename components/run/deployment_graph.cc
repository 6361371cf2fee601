#include "run/deployment_graph.h"

#include <fmt/format.h>

#include <set>

namespace sbw {
namespace {

// One component of the deployment, its remaps applied; throws ConfigError
// naming a remapped port the type does not have.
std::unique_ptr<Component> build_one(const Deployment& d, const ComponentSpec& spec, const ComponentType& type,
                                     const BuildContext& base) {
  BuildContext ctx = base;
  ctx.seed = component_seed(d, spec.name);
  ctx.every = spec.every;
  ctx.where = spec.where;
  ctx.where.path += ".params";
  ctx.name = spec.name;
  ctx.remap = spec.remap;
  std::unique_ptr<Component> c = type.create(spec.name, *spec.params, ctx);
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
      throw_config_error(
          at, fmt::format("component type '{}' has no port '{}' (ports: {})", spec.type, port, fmt::join(ports, ", ")));
    }
  }
  return c;
}

FaultRun fault_run_of(const Deployment& d) {
  FaultRun run{d.period_ns, d.steps, d.seed, d.mode == "realtime", {}};
  for (const ComponentSpec& c : d.components) run.components.push_back(c.name);
  return run;
}

}  // namespace

DeploymentGraph::DeploymentGraph(const Deployment& d, const ComponentRegistry& registry, const BuildOptions& options)
    : d_(d), registry_(registry), options_(options) {
  registry_.check(d_);
  faults_ = std::make_shared<const FaultSet>(d_.faults, fault_run_of(d_), registry_);
  // The components that read every topic are built after the others, which
  // publish those topics; each component once.
  std::vector<std::unique_ptr<Component>> built(d_.components.size());
  std::vector<PublishedTopic> published;
  for (bool topic_readers : {false, true}) {
    for (std::size_t i = 0; i < d_.components.size(); ++i) {
      const ComponentSpec& spec = d_.components[i];
      const ComponentType* type = registry_.find(spec.type);  // checked when the deployment was parsed
      if (type->reads_every_topic != topic_readers) continue;
      const bool runs_here = options_.process.empty() || spec.process == options_.process;
      BuildContext ctx;
      ctx.period_ns = d_.period_ns;
      ctx.steps = d_.steps;
      ctx.faults = faults_;
      if (runs_here) {
        ctx.out_dir = options_.out_dir;
        ctx.files = options_.files;
      }
      if (topic_readers) ctx.topics = published;
      built[i] = build_one(d_, spec, *type, ctx);
      if (!topic_readers)
        for (const OutputPortBase* o : built[i]->outputs()) {
          for (const PublishedTopic& p : published)
            if (p.topic == o->topic())
              throw ConfigError(fmt::format("topic '{}' is published twice: by '{}' and by output '{}' of '{}'",
                                            p.topic, p.producer, o->name(), spec.name));
          published.push_back(PublishedTopic{o->topic(), &o->type(), spec.name});
        }
    }
  }
  // Topics in deployment order (a recorder of "all topics" records them in this order).
  std::vector<PublishedTopic> topics;
  for (const std::unique_ptr<Component>& c : built)
    for (const OutputPortBase* o : c->outputs()) topics.push_back(PublishedTopic{o->topic(), &o->type(), c->name()});
  faults_->check_targets(topics);
  for (std::size_t i = 0; i < built.size(); ++i)
    built_.push_back(ScheduledComponent{std::move(built[i]), d_.components[i].every});
  if (options_.check_wiring) {
    try {
      order_ = execution_order(built_);
    } catch (const WiringError& e) {
      const ComponentSpec* spec = d_.find(e.component());
      if (spec == nullptr) throw;
      throw ConfigError(spec->where.prefix() + ": " + e.what());
    }
  }
  // Every fault must act somewhere: sensor and communication faults on some consumer's input.
  std::set<std::string> delivered;
  for (const ScheduledComponent& sc : built_)
    for (const InputPortBase* in : sc.component->inputs())
      for (const FaultInstance* f :
           faults_->deliveries(in->topic(), sc.component->name(), is_observer(sc.component->name())))
        delivered.insert(f->name());
  faults_->check_applied(delivered);
  for (const ScheduledComponent& sc : built_) {
    const Component& c = *sc.component;
    for (const OutputPortBase* o : c.outputs()) topics_.producer[o->topic()] = {c.name(), sc.every, &o->type()};
    for (const InputPortBase* in : c.inputs()) {
      topics_.readers[in->topic()].insert(c.name());
      topics_.delay[{in->topic(), c.name()}] = in->delay() == Delay::kDelayed ? 1 : 0;
    }
    topics_.every[c.name()] = sc.every;
  }
}

bool DeploymentGraph::is_observer(const std::string& component) const {
  const ComponentSpec* spec = d_.find(component);
  const ComponentType* type = spec != nullptr ? registry_.find(spec->type) : nullptr;
  return type != nullptr && type->role == ComponentRole::kObserver;
}

std::vector<ScheduledComponent> DeploymentGraph::take_components() {
  if (taken_) throw std::logic_error("DeploymentGraph: the components were taken already");
  taken_ = true;
  std::vector<ScheduledComponent> mine;
  for (std::size_t i = 0; i < built_.size(); ++i)
    if (options_.process.empty() || d_.components[i].process == options_.process) mine.push_back(std::move(built_[i]));
  return mine;
}

RunGraph::RunGraph(DeploymentGraph& graph, Transport& transport, const std::map<std::string, RemoteProducer>& remote)
    : faults_(graph.faults()) {
  const Deployment& d = graph.deployment();
  std::vector<ScheduledComponent> built = graph.take_components();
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
      for (const FaultInstance* f : faults_->deliveries(in->topic(), name, graph.is_observer(name)))
        deliveries.push_back({name, in->name(), f, &in->type()});
  }
  std::set<std::string> mine;
  for (const ScheduledComponent& sc : built) mine.insert(sc.component->name());
  executor_ =
      std::make_unique<Executor>(std::move(built), transport, RunIdentity{d.run_id, d.hash, d.period_ns}, remote);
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
