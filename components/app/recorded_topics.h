#pragma once
// Topics served from recorded samples: the CDR messages of MCAP files (a
// run's recording.mcap, or the outputs each process logged for the run's
// after-run observers, app/output_log.h), by the step in each sample's
// header. `sbw replay` runs one component on them; dds.observers: after_run
// runs the recorder's process on them once the run is over.
//
// A channel reads step k as the sample whose header says k (so delayed
// inputs and slower producers read the step they would have read live); a
// holding channel gives, when step k is missing, the newest sample before it
// - what a real-time consumer holds. What the component publishes is kept,
// by step, for its own readers and for comparison.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "runtime/transport.h"

namespace sbw {

// Recorded CDR samples: topic -> header step -> bytes (encapsulation included).
using RecordedTopics = std::map<std::string, std::map<int64_t, std::string>>;

// Adds every CDR topic of an MCAP file (not the `TOPIC.delivered` and fault
// channels of a recording) to `out`. A sample recorded again at later steps
// (a slower producer, held) is kept once. Throws naming the file if it is unreadable.
void read_recorded_topics(const std::string& mcap_path, RecordedTopics& out);

using Sample = std::shared_ptr<void>;  // a sample of a topic type, destroyed by that type
Sample make_sample(const TopicType& type);
// Decodes the CDR bytes of one recorded message into `sample`.
void decode_sample(const TopicType& type, const std::string& bytes, void* sample);

class RecordedTopicChannel final : public Channel {
 public:
  RecordedTopicChannel(const std::string& topic, const TopicType& type, const std::map<int64_t, std::string>* recorded,
                  bool hold);
  const TopicType& type() const override { return type_; }
  bool publish(const void* sample) override;
  const void* read(int64_t step) override;
  const void* read_newest(int64_t step, SteadyClock::time_point) override { return read(step); }
  RunOutcome failure() const override;
  void reset() override { published_.clear(); }

  const std::map<int64_t, Sample>& published() const { return published_; }
  const std::map<int64_t, std::string>* recorded() const { return recorded_; }

 private:
  std::string topic_;
  const TopicType& type_;
  const std::map<int64_t, std::string>* recorded_;
  bool hold_;
  Sample scratch_;
  int64_t decoded_step_ = -1;  // the recorded step in scratch_
  std::map<int64_t, Sample> published_;
};

class RecordedTransport final : public Transport {
 public:
  // realtime: a real-time run, replayed as fast as it goes: channels hold the
  // newest sample before a missing step, and sleep_until returns at once.
  RecordedTransport(const RecordedTopics& recorded, bool realtime) : recorded_(recorded), hold_(realtime) {}
  std::string name() const override { return "recorded"; }
  std::shared_ptr<Channel> open_channel(const std::string& topic, const TopicType& type) override;
  void sleep_until(SteadyClock::time_point) override {}
  const std::map<std::string, std::shared_ptr<RecordedTopicChannel>>& channels() const { return channels_; }

 private:
  const RecordedTopics& recorded_;
  bool hold_;
  std::map<std::string, std::shared_ptr<RecordedTopicChannel>> channels_;
};

}  // namespace sbw
