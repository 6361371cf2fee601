#pragma once
// Topics served from recorded samples: the CDR messages of MCAP files (a
// run's recording.mcap, or the outputs each process logged for the run's
// after-run observers, launch/output_log.h), by the step in each sample's
// header. `sbw replay` runs one component on them; dds.observers: after_run
// runs the recorder's process on them once the run is over.
//
// A channel reads step k as the sample whose header says k (so delayed
// inputs and slower producers read the step they would have read live); a
// holding channel gives, when step k is missing, the newest sample before it
// - what a real-time consumer holds. What the component publishes is kept,
// by step, for its own readers and for comparison.
//
// The samples are either all in memory (RecordedTopics: a replay compares
// every step) or streamed from the files as the steps go (StreamedTopics:
// the logs of a run of any length, in bounded memory).

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "recording/mcap_reader.h"
#include "runtime/transport.h"

namespace sbw {

// Recorded CDR samples: topic -> header step -> bytes (encapsulation included).
using RecordedTopics = std::map<std::string, std::map<int64_t, std::string>>;

// Adds every CDR topic of an MCAP file (not the `TOPIC.delivered` and fault
// channels of a recording) to `out`. A sample recorded again at later steps
// (a slower producer, held) is kept once. Throws naming the file if it is unreadable.
void read_recorded_topics(const std::string& mcap_path, RecordedTopics& out);

// MCAP files whose messages come in step order in each file (a process's
// log: it publishes step k before step k+1), read as the steps go: once
// advance_to(k) returned, every sample of a step <= k has been read, and of
// each topic the newest kKept stay (a consumer reads at most a few steps back).
class StreamedTopics {
 public:
  static constexpr std::size_t kKept = 64;
  explicit StreamedTopics(const std::vector<std::string>& paths);  // throws naming a file it cannot open
  ~StreamedTopics();
  void advance_to(int64_t step);
  // The samples of `topic` read so far (the newest kKept); a stable address.
  const std::map<int64_t, std::string>& samples(const std::string& topic) { return topics_[topic]; }
  // The newest step any of the files holds, or -1: one pass over them.
  static int64_t last_step(const std::vector<std::string>& paths);

 private:
  struct File;
  std::vector<std::unique_ptr<File>> files_;
  RecordedTopics topics_;
  int64_t advanced_ = -1;
};

using Sample = std::shared_ptr<void>;  // a sample of a topic type, destroyed by that type
Sample make_sample(const TopicType& type);
// Decodes the CDR bytes of one recorded message into `sample`.
void decode_sample(const TopicType& type, const std::string& bytes, void* sample);

class RecordedTopicChannel final : public Channel {
 public:
  // stream: advanced to each step read (nullptr: `recorded` holds them all).
  // keep_published: every published step (a replay compares them), else the newest kKept.
  RecordedTopicChannel(const std::string& topic, const TopicType& type, const std::map<int64_t, std::string>* recorded,
                       bool hold, StreamedTopics* stream, bool keep_published);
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
  StreamedTopics* stream_;
  bool keep_published_;
  Sample scratch_;
  int64_t decoded_step_ = -1;  // the recorded step in scratch_
  std::map<int64_t, Sample> published_;
};

class RecordedTransport final : public Transport {
 public:
  // realtime: a real-time run, replayed as fast as it goes: channels hold the
  // newest sample before a missing step, and sleep_until returns at once.
  RecordedTransport(const RecordedTopics& recorded, bool realtime) : recorded_(&recorded), hold_(realtime) {}
  RecordedTransport(StreamedTopics& stream, bool realtime) : stream_(&stream), hold_(realtime) {}
  std::string name() const override { return "recorded"; }
  std::shared_ptr<Channel> open_channel(const std::string& topic, const TopicType& type) override;
  void sleep_until(SteadyClock::time_point) override {}
  const std::map<std::string, std::shared_ptr<RecordedTopicChannel>>& channels() const { return channels_; }

 private:
  const RecordedTopics* recorded_ = nullptr;
  StreamedTopics* stream_ = nullptr;
  bool hold_;
  std::map<std::string, std::shared_ptr<RecordedTopicChannel>> channels_;
};

}  // namespace sbw
