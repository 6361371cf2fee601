#pragma once
// The sensor and communication faults on one input of one consumer, in
// declaration order, between the channel and the port: what the consumer
// gets for each produced sample. A lost sample leaves the consumer with the
// last one it got (or its initial value before the first).

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "runtime/faults.h"
#include "runtime/topic_type.h"

namespace sbw {

class DeliveryChain {
 public:
  explicit DeliveryChain(const TopicType& type) : type_(type), last_(type.create()) {}
  ~DeliveryChain() { type_.destroy(last_); }
  DeliveryChain(const DeliveryChain&) = delete;
  DeliveryChain& operator=(const DeliveryChain&) = delete;

  void add(std::string fault, std::unique_ptr<SampleManipulator> m) {
    may_lose_ |= m->may_lose();
    links_.emplace_back(std::move(fault), std::move(m));
  }

  // The sample the consumer gets for `produced`, the producer's sample of
  // `step`; nullptr: nothing delivered yet (the port's initial value).
  const void* deliver(const void* produced, int64_t step) {
    if (step == last_step_) return current_;  // the same sample again (a slower producer, a hold)
    last_step_ = step;
    const void* s = produced;
    for (auto& [name, m] : links_)
      if ((s = m->deliver(s, step)) == nullptr) break;
    if (s == nullptr) return current_ = (have_last_ ? last_ : nullptr);
    if (!may_lose_) return current_ = s;  // valid until the next step: nothing to hold
    type_.copy(s, last_);
    have_last_ = true;
    return current_ = last_;
  }

  void reset() {
    have_last_ = false;
    last_step_ = -1;
    current_ = nullptr;
    for (auto& [name, m] : links_) m->reset();
  }

  // Deliveries each fault changed, dropped or rejected.
  std::vector<std::pair<std::string, int64_t>> events() const {
    std::vector<std::pair<std::string, int64_t>> out;
    for (const auto& [name, m] : links_) out.emplace_back(name, m->events());
    return out;
  }

 private:
  const TopicType& type_;
  std::vector<std::pair<std::string, std::unique_ptr<SampleManipulator>>> links_;
  void* last_;
  bool have_last_ = false;
  bool may_lose_ = false;
  int64_t last_step_ = -1;
  const void* current_ = nullptr;  // what the last deliver() returned
};

}  // namespace sbw
