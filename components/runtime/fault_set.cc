#include "runtime/fault_set.h"

#include <fmt/format.h>

#include <algorithm>

#include "runtime/hashing.h"

namespace sbw {

const char* fault_category_name(FaultCategory c) {
  switch (c) {
    case FaultCategory::kActuator:
      return "actuator";
    case FaultCategory::kSensor:
      return "sensor";
    case FaultCategory::kCommunication:
      return "communication";
    case FaultCategory::kTiming:
      return "timing";
    case FaultCategory::kEnvironment:
      break;
  }
  return "environment";
}

FaultSet::FaultSet(const std::vector<FaultSpec>& faults, const FaultRun& run, const ComponentRegistry& registry)
    : specs_(faults), period_s_(static_cast<double>(run.period_ns) * 1e-9) {
  auto is_component = [&run](const std::string& name) {
    return std::find(run.components.begin(), run.components.end(), name) != run.components.end();
  };
  for (const FaultSpec& spec : specs_) {
    const ConfigLocation& target_at = spec.target_at;
    const FaultKindType* kind = registry.find_fault_kind(spec.kind);  // checked when parsed
    const uint64_t seed = static_cast<uint64_t>(run.seed);
    FaultInstance f{&spec,
                    kind,
                    FaultSchedule(spec.schedule, run.period_ns, run.steps, mix64(seed ^ fnv1a64("fault:" + spec.name)),
                                  spec.schedule_at),
                    mix64(seed ^ fnv1a64("fault-effect:" + spec.name)),
                    "",
                    ""};
    switch (kind->category) {
      case FaultCategory::kActuator:
      case FaultCategory::kCommunication:
        f.topic = spec.target;
        break;
      case FaultCategory::kSensor: {
        const std::size_t dot = spec.target.find('.');
        if (dot == std::string::npos)
          throw_config_error(target_at,
                             fmt::format("a sensor fault targets a field: TOPIC.FIELD, got '{}'", spec.target));
        f.topic = spec.target.substr(0, dot);
        f.field = spec.target.substr(dot + 1);
        break;
      }
      case FaultCategory::kTiming:
      case FaultCategory::kEnvironment: {
        if (!is_component(spec.target))
          throw_config_error(target_at, fmt::format("no component '{}' (components: {})", spec.target,
                                                    fmt::join(run.components, ", ")));
        if (kind->category == FaultCategory::kTiming && !run.realtime)
          throw_config_error(spec.kind_at, "timing faults act in mode: realtime only (lockstep never reads a clock)");
        break;
      }
    }
    for (std::size_t i = 0; i < spec.consumers.size(); ++i)
      if (!is_component(spec.consumers[i]))
        throw_config_error(spec.consumers_at.item(i, YAML::Node()),
                           fmt::format("no component '{}'", spec.consumers[i]));
    faults_.push_back(std::move(f));
  }
}

void FaultSet::check_targets(const std::vector<PublishedTopic>& topics) const {
  auto published = [&topics](const std::string& topic) -> const PublishedTopic* {
    for (const PublishedTopic& p : topics)
      if (p.topic == topic) return &p;
    return nullptr;
  };
  auto topic_names = [&topics] {
    std::vector<std::string> names;
    for (const PublishedTopic& p : topics) names.push_back(p.topic);
    return fmt::format("{}", fmt::join(names, ", "));
  };
  for (const FaultInstance& f : faults_) {
    if (f.topic.empty()) continue;  // a component's (timing, environment)
    const PublishedTopic* p = published(f.topic);
    if (p == nullptr)
      throw_config_error(f.spec->target_at,
                         fmt::format("no component publishes topic '{}' (published: {})", f.topic, topic_names()));
    if (!f.field.empty() && p->type->field_index(f.field) < 0)
      throw_config_error(f.spec->target_at, fmt::format("topic '{}' ({}) has no field '{}' (fields: {})", f.topic,
                                                        p->type->name(), f.field, fmt::join(p->type->fields(), ", ")));
  }
}

std::vector<const FaultInstance*> FaultSet::on(FaultCategory category, const std::string& target) const {
  std::vector<const FaultInstance*> out;
  for (const FaultInstance& f : faults_)
    if (f.category() == category && (f.topic == target || (f.topic.empty() && f.spec->target == target)))
      out.push_back(&f);
  return out;
}

std::vector<const FaultInstance*> FaultSet::deliveries(const std::string& topic, const std::string& consumer,
                                                       bool observer) const {
  std::vector<const FaultInstance*> out;
  for (const FaultInstance* f : deliveries_on(topic)) {
    const std::vector<std::string>& listed = f->spec->consumers;
    const bool named = std::find(listed.begin(), listed.end(), consumer) != listed.end();
    if (listed.empty() ? !observer : named) out.push_back(f);
  }
  return out;
}

std::vector<const FaultInstance*> FaultSet::deliveries_on(const std::string& topic) const {
  std::vector<const FaultInstance*> out;
  for (const FaultInstance& f : faults_)
    if ((f.category() == FaultCategory::kSensor || f.category() == FaultCategory::kCommunication) && f.topic == topic)
      out.push_back(&f);
  return out;
}

std::unique_ptr<SampleManipulator> FaultSet::manipulator(const FaultInstance& f, const TopicType& type) const {
  DeliveryContext c;
  c.type = &type;
  c.field = f.field.empty() ? -1 : type.field_index(f.field);
  c.schedule = &f.schedule;
  c.seed = f.seed;
  c.period = period_s_;
  c.where = f.spec->where;
  c.where.path += ".params";
  std::shared_ptr<DeliveryMemo>& memo = memos_[f.name()];
  if (!memo) memo = std::make_shared<DeliveryMemo>();
  c.memo = memo;
  return f.kind->delivery(*f.spec->params, c);
}

void FaultSet::check_applied(const std::set<std::string>& delivered) const {
  for (const FaultInstance& f : faults_) {
    const bool applied = f.category() == FaultCategory::kSensor || f.category() == FaultCategory::kCommunication
                             ? delivered.count(f.name()) > 0
                         : f.category() == FaultCategory::kTiming ? true
                                                                  : claimed_.count(f.name()) > 0;
    if (applied) continue;
    const ConfigLocation& at = f.spec->target_at;
    switch (f.category()) {
      case FaultCategory::kActuator:
        throw_config_error(at, fmt::format("no fault_injector produces topic '{}': an actuator fault acts in the fault "
                                           "injector that publishes its target",
                                           f.topic));
      case FaultCategory::kEnvironment:
        throw_config_error(
            at, fmt::format("component '{}' does not take environment faults (a plant does)", f.spec->target));
      default:
        throw_config_error(at, fmt::format("no component it acts on reads topic '{}'", f.topic));
    }
  }
}

}  // namespace sbw
