#include "app/recorded_topics.h"

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fmt/format.h>

#include <cstring>

#include "recorder/mcap_reader.h"

namespace sbw {
namespace {

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// The step in a recorded sample's header: every topic type starts with
// SampleHeader {run_id, step, ...} (idl/sbw_topics.idl), after the 4-byte
// encapsulation: bytes 12..19, little-endian.
int64_t header_step(const McapMessageView& m) {
  int64_t step = -1;
  if (m.size >= 20) std::memcpy(&step, m.data + 12, 8);
  return step;
}

}  // namespace

void read_recorded_topics(const std::string& path, RecordedTopics& recorded) {
  std::map<uint16_t, McapChannelInfo> channels;
  read_mcap(path, channels, [&](const McapMessageView& m) {
    const McapChannelInfo& ch = channels.at(m.channel);
    if (ch.message_encoding != "cdr" || ends_with(ch.topic, ".delivered")) return;
    recorded[ch.topic].emplace(header_step(m), std::string(m.data, m.size));
  });
}

Sample make_sample(const TopicType& type) {
  return Sample(type.create(), [&type](void* p) { type.destroy(p); });
}

void decode_sample(const TopicType& type, const std::string& bytes, void* sample) {
  std::string copy = bytes;  // fastcdr reads from a mutable buffer
  eprosima::fastcdr::FastBuffer buffer(copy.data(), copy.size());
  eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
  cdr.read_encapsulation();
  type.deserialize(cdr, sample);
}

RecordedTopicChannel::RecordedTopicChannel(const std::string& topic, const TopicType& type,
                                 const std::map<int64_t, std::string>* recorded, bool hold)
    : topic_(topic), type_(type), recorded_(recorded), hold_(hold), scratch_(make_sample(type)) {}

bool RecordedTopicChannel::publish(const void* sample) {
  Sample copy = make_sample(type_);
  type_.copy(sample, copy.get());
  published_[type_.header(sample).step()] = copy;
  return true;
}

const void* RecordedTopicChannel::read(int64_t step) {
  if (auto it = published_.find(step); it != published_.end()) return it->second.get();  // its own output
  if (recorded_ == nullptr || recorded_->empty()) return nullptr;
  auto it = recorded_->find(step);
  if (it == recorded_->end()) {
    if (!hold_) return nullptr;
    it = recorded_->upper_bound(step);  // the first after it; the one before is the newest
    if (it == recorded_->begin()) return nullptr;
    --it;
  }
  if (decoded_step_ != it->first) {
    decode_sample(type_, it->second, scratch_.get());
    decoded_step_ = it->first;
  }
  return scratch_.get();
}

RunOutcome RecordedTopicChannel::failure() const {
  if (recorded_ == nullptr || recorded_->empty())
    return RunOutcome::failure(FailureKind::kMissingInput, -1, "", fmt::format("no recorded sample of '{}'", topic_));
  return RunOutcome::failure(FailureKind::kMissingInput, -1, "",
                             fmt::format("not recorded (the samples of '{}' cover steps {} to {})", topic_,
                                         recorded_->begin()->first, recorded_->rbegin()->first));
}

std::shared_ptr<Channel> RecordedTransport::open_channel(const std::string& topic, const TopicType& type) {
  auto& ch = channels_[topic];
  if (!ch) {
    auto it = recorded_.find(topic);
    ch = std::make_shared<RecordedTopicChannel>(topic, type, it == recorded_.end() ? nullptr : &it->second, hold_);
  }
  return ch;
}

}  // namespace sbw
