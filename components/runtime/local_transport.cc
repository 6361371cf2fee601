#include "runtime/local_transport.h"

#include <array>

namespace sbw {
namespace {

template <class T>
class LocalChannel : public Channel<T> {
 public:
  bool publish(const T& sample) override {
    newest_ ^= 1;  // the older of the two slots becomes the newest
    slots_[newest_] = sample;
    steps_[newest_] = sample.header().step();
    return true;
  }
  const T* read(int64_t step) override {
    if (steps_[newest_] == step) return &slots_[newest_];
    if (steps_[newest_ ^ 1] == step) return &slots_[newest_ ^ 1];
    return nullptr;
  }
  const T* read_newest(int64_t step, std::chrono::steady_clock::time_point) override {
    // Sequential execution: whatever is here now is all there will be.
    if (steps_[newest_] >= 0 && steps_[newest_] <= step) return &slots_[newest_];
    if (steps_[newest_ ^ 1] >= 0 && steps_[newest_ ^ 1] <= step) return &slots_[newest_ ^ 1];
    return nullptr;
  }

 private:
  std::array<T, 2> slots_{};
  std::array<int64_t, 2> steps_{-1, -1};
  int newest_ = 1;
};

}  // namespace

std::shared_ptr<ChannelBase> LocalTransport::open_channel(const std::string& topic, TopicKind kind) {
  auto it = channels_.find(topic);
  if (it != channels_.end()) return it->second;
  std::shared_ptr<ChannelBase> ch =
      dispatch_topic(kind, [](auto sample) -> std::shared_ptr<ChannelBase> {
        return std::make_shared<LocalChannel<decltype(sample)>>();
      });
  channels_[topic] = ch;
  return ch;
}

}  // namespace sbw
