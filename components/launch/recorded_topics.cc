#include "launch/recorded_topics.h"

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fmt/format.h>

#include <algorithm>
#include <cstring>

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

// Whether a recorded message is a sample of a topic (not a recording's
// `TOPIC.delivered` or `faults` channel).
bool is_topic_sample(const McapChannelInfo& ch) {
  return ch.message_encoding == "cdr" && !ends_with(ch.topic, ".delivered");
}

}  // namespace

void read_recorded_topics(const std::string& path, RecordedTopics& recorded) {
  std::map<uint16_t, McapChannelInfo> channels;
  read_mcap(path, channels, [&](const McapMessageView& m) {
    const McapChannelInfo& ch = channels.at(m.channel);
    if (is_topic_sample(ch)) recorded[ch.topic].emplace(header_step(m), std::string(m.data, m.size));
  });
}

struct StreamedTopics::File {
  std::map<uint16_t, McapChannelInfo> channels;
  std::unique_ptr<McapStream> stream;
  McapMessageView next;  // read, not yet taken (its step is beyond the last advance)
  bool has_next = false;
};

StreamedTopics::StreamedTopics(const std::vector<std::string>& paths) {
  for (const std::string& path : paths) {
    auto f = std::make_unique<File>();
    f->stream = std::make_unique<McapStream>(path, f->channels);
    files_.push_back(std::move(f));
  }
}

StreamedTopics::~StreamedTopics() = default;

void StreamedTopics::advance_to(int64_t step) {
  if (step <= advanced_) return;
  advanced_ = step;
  for (auto& f : files_) {
    for (;;) {
      if (!f->has_next) {
        if (!f->stream->next(f->next)) break;
        f->has_next = true;
      }
      if (header_step(f->next) > step) break;
      f->has_next = false;
      const McapChannelInfo& ch = f->channels.at(f->next.channel);
      if (!is_topic_sample(ch)) continue;
      std::map<int64_t, std::string>& samples = topics_[ch.topic];
      samples.emplace(header_step(f->next), std::string(f->next.data, f->next.size));
      while (samples.size() > kKept) samples.erase(samples.begin());
    }
  }
}

int64_t StreamedTopics::last_step(const std::vector<std::string>& paths) {
  int64_t last = -1;
  for (const std::string& path : paths) {
    std::map<uint16_t, McapChannelInfo> channels;
    read_mcap(path, channels, [&](const McapMessageView& m) {
      if (is_topic_sample(channels.at(m.channel))) last = std::max(last, header_step(m));
    });
  }
  return last;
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
                                           const std::map<int64_t, std::string>* recorded, bool hold,
                                           StreamedTopics* stream, bool keep_published)
    : topic_(topic),
      type_(type),
      recorded_(recorded),
      hold_(hold),
      stream_(stream),
      keep_published_(keep_published),
      scratch_(make_sample(type)) {}

bool RecordedTopicChannel::publish(const void* sample) {
  Sample copy = make_sample(type_);
  type_.copy(sample, copy.get());
  published_[type_.header(sample).step()] = copy;
  if (!keep_published_)
    while (published_.size() > StreamedTopics::kKept) published_.erase(published_.begin());
  return true;
}

const void* RecordedTopicChannel::read(int64_t step) {
  if (auto it = published_.find(step); it != published_.end()) return it->second.get();  // its own output
  if (stream_ != nullptr) stream_->advance_to(step);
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
                             fmt::format("not recorded (the newest samples of '{}' read are of steps {} to {})", topic_,
                                         recorded_->begin()->first, recorded_->rbegin()->first));
}

std::shared_ptr<Channel> RecordedTransport::open_channel(const std::string& topic, const TopicType& type) {
  auto& ch = channels_[topic];
  if (!ch) {
    const std::map<int64_t, std::string>* samples = nullptr;
    if (stream_ != nullptr) {
      samples = &stream_->samples(topic);
    } else if (auto it = recorded_->find(topic); it != recorded_->end()) {
      samples = &it->second;
    }
    ch = std::make_shared<RecordedTopicChannel>(topic, type, samples, hold_, stream_,
                                                /*keep_published=*/stream_ == nullptr);
  }
  return ch;
}

}  // namespace sbw
