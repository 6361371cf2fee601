#include "runtime/component.h"

#include <fmt/format.h>

namespace sbw {

bool InputPortBase::fetch(int64_t step) {
  if (step < 0) {
    current_ = initial_;
    return true;
  }
  const void* s = channel_->read(step);
  if (s == nullptr) return false;
  current_ = s;
  received_ = true;
  return true;
}

int64_t InputPortBase::fetch_newest(int64_t step, SteadyClock::time_point deadline) {
  if (step < 0) {
    current_ = initial_;
    return -1;
  }
  const void* s = channel_->read_newest(step, deadline);
  if (s == nullptr) {
    current_ = initial_;
    return -1;
  }
  current_ = s;
  received_ = true;
  return type_.header(s).step();
}

void OutputPortBase::bind(std::shared_ptr<Channel> channel, uint64_t run_id, const std::string& producer,
                          uint64_t deployment_hash) {
  channel_ = std::move(channel);
  msg::SampleHeader& h = type_.header(sample_ptr());
  h.run_id(run_id);
  h.producer(producer);
  h.deployment_hash(deployment_hash);
}

std::string OutputPortBase::why_not() const {
  const std::string why = channel_->failure().message;
  return why.empty() ? std::string("publish failed") : why;
}

InputPortBase& Component::declare_input(const std::string& name, const TopicType& type, Delay delay) {
  check_declarable(name);
  auto* port = new AnyInputPort(name, type, delay);
  inputs_.emplace_back(port);
  input_ptrs_.push_back(port);
  return *port;
}

void Component::check_declarable(const std::string& port) const {
  if (sealed_) throw std::logic_error(fmt::format("component '{}' declares port '{}' after it was wired", name_, port));
  for (const auto& p : inputs_)
    if (p->name() == port) throw std::logic_error(fmt::format("component '{}' declares port '{}' twice", name_, port));
  for (const auto& p : outputs_)
    if (p->name() == port) throw std::logic_error(fmt::format("component '{}' declares port '{}' twice", name_, port));
}

}  // namespace sbw
