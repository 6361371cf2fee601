#include "runtime/local_transport.h"

#include <fmt/format.h>

#include <array>
#include <stdexcept>

namespace sbw {
namespace {

class LocalChannel final : public Channel {
 public:
  explicit LocalChannel(const TopicType& type) : type_(type), slots_{type.create(), type.create()} {}
  ~LocalChannel() override {
    for (void* s : slots_) type_.destroy(s);
  }
  const TopicType& type() const override { return type_; }
  bool publish(const void* sample) override {
    newest_ ^= 1;  // the older of the two slots becomes the newest
    type_.copy(sample, slots_[newest_]);
    steps_[newest_] = type_.header(sample).step();
    return true;
  }
  const void* read(int64_t step) override {
    if (steps_[newest_] == step) return slots_[newest_];
    if (steps_[newest_ ^ 1] == step) return slots_[newest_ ^ 1];
    return nullptr;
  }
  const void* read_newest(int64_t step, SteadyClock::time_point) override {
    // Sequential execution: whatever is here now is all there will be.
    if (steps_[newest_] >= 0 && steps_[newest_] <= step) return slots_[newest_];
    if (steps_[newest_ ^ 1] >= 0 && steps_[newest_ ^ 1] <= step) return slots_[newest_ ^ 1];
    return nullptr;
  }
  void reset() override {
    steps_ = {-1, -1};
    newest_ = 1;
  }

 private:
  const TopicType& type_;
  std::array<void*, 2> slots_;
  std::array<int64_t, 2> steps_{-1, -1};
  int newest_ = 1;
};

}  // namespace

std::shared_ptr<Channel> LocalTransport::open_channel(const std::string& topic, const TopicType& type) {
  auto it = channels_.find(topic);
  if (it != channels_.end()) {
    if (!it->second->type().same_as(type))
      throw std::logic_error(fmt::format("local transport: topic '{}' opened as {} and as {}", topic,
                                         it->second->type().name(), type.name()));
    return it->second;
  }
  auto ch = std::make_shared<LocalChannel>(type);
  channels_[topic] = ch;
  return ch;
}

void LocalTransport::reset() {
  for (auto& [topic, ch] : channels_) ch->reset();
}

}  // namespace sbw
