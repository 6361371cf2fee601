#pragma once
// The faults of one run, resolved: each `faults:` entry with its kind, its
// schedule in steps and its own seed. Built once per process from the
// deployment (run/deployment_graph.h), identical in every process of a
// distributed run.

#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "runtime/faults.h"
#include "runtime/registry.h"

namespace sbw {

struct FaultInstance {
  const FaultSpec* spec = nullptr;
  const FaultKindType* kind = nullptr;
  FaultSchedule schedule;
  uint64_t seed = 0;
  std::string topic;  // actuator, communication: the target; sensor: the target's topic part
  std::string field;  // sensor: the target's field part
  const std::string& name() const { return spec->name; }
  FaultCategory category() const { return kind->category; }
};

// What a fault set needs to know of the run it is for.
struct FaultRun {
  int64_t period_ns = 0;
  int64_t steps = 0;
  int64_t seed = 0;
  bool realtime = false;
  std::vector<std::string> components;  // the run's component names
};

class FaultSet {
 public:
  // Resolves every entry (kind, schedule, seeds) and checks the targets that
  // name components. Throws ConfigError at the entry.
  FaultSet(const std::vector<FaultSpec>& faults, const FaultRun& run, const ComponentRegistry& registry);
  FaultSet(const FaultSet&) = delete;  // its instances point into its own entries
  FaultSet& operator=(const FaultSet&) = delete;
  // Checks the targets that name topics against those the run's components
  // publish (known once they are built). Throws ConfigError at the entry.
  void check_targets(const std::vector<PublishedTopic>& topics) const;

  const std::vector<FaultInstance>& faults() const { return faults_; }
  double period() const { return period_s_; }

  // Actuator faults on a topic, environment or timing faults on a component, in declaration order.
  std::vector<const FaultInstance*> on(FaultCategory category, const std::string& target) const;
  // Sensor and communication faults that act on `consumer`'s input of `topic`,
  // in declaration order (an observer gets only those that list it).
  std::vector<const FaultInstance*> deliveries(const std::string& topic, const std::string& consumer,
                                               bool observer) const;
  // Every sensor and communication fault on `topic`.
  std::vector<const FaultInstance*> deliveries_on(const std::string& topic) const;
  // A fresh manipulator of a sensor or communication fault for one consumer.
  std::unique_ptr<SampleManipulator> manipulator(const FaultInstance& f, const TopicType& type) const;

  // Components say which faults they apply (actuator, environment); after
  // building a whole deployment, check_applied() names one that nothing applies.
  void claim(const FaultInstance& f) const { claimed_.insert(f.name()); }
  void check_applied(const std::set<std::string>& delivered) const;

 private:
  std::vector<FaultInstance> faults_;
  std::vector<FaultSpec> specs_;  // the entries the instances point to
  double period_s_ = 0;
  mutable std::map<std::string, std::shared_ptr<DeliveryMemo>> memos_;  // by fault
  mutable std::set<std::string> claimed_;
};

}  // namespace sbw
