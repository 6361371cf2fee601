#include "launch/output_log.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "run/run_files.h"
#include "recording/mcap_writer.h"
#include "recording/recorded_channels.h"
#include "runtime/cdr_encoding.h"

namespace sbw {
namespace {

// A logged topic's channel: logs each published sample, then hands it on.
class LoggedChannel final : public Channel {
 public:
  LoggedChannel(std::shared_ptr<Channel> inner, LoggingTransport& log, std::size_t index)
      : inner_(std::move(inner)), log_(log), index_(index) {}
  const TopicType& type() const override { return inner_->type(); }
  bool publish(const void* sample) override {
    log_.log(index_, inner_->type(), sample);
    if (!log_.error().empty()) return false;  // a recording with a hole is worse than a run that stops
    return inner_->publish(sample);
  }
  const void* read(int64_t step) override { return inner_->read(step); }
  const void* read_newest(int64_t step, SteadyClock::time_point deadline) override {
    return inner_->read_newest(step, deadline);
  }
  RunOutcome failure() const override {
    if (!log_.error().empty()) return RunOutcome::failure(FailureKind::kPublishFailed, -1, "", log_.error());
    return inner_->failure();
  }
  void reset() override { inner_->reset(); }

 private:
  std::shared_ptr<Channel> inner_;
  LoggingTransport& log_;
  std::size_t index_;
};

}  // namespace

std::string output_log_path(const std::string& out_dir, const std::string& process) {
  return out_dir + "/" + kProcessDir + "/" + process + ".outputs.mcap";
}

std::vector<std::string> output_log_paths(const Deployment& d, const std::string& out_dir) {
  std::vector<std::string> paths;
  for (const std::string& process : d.processes()) {
    const std::string path = output_log_path(out_dir, process);
    std::error_code ec;
    if (std::filesystem::exists(path, ec)) paths.push_back(path);
  }
  return paths;
}

LoggingTransport::LoggingTransport(std::unique_ptr<Transport> inner, const std::string& path,
                                   const std::vector<std::string>& topics, int64_t period_ns)
    : inner_(std::move(inner)),
      topics_(topics),
      period_ns_(period_ns),
      // Uncompressed, no index: the cheapest to write, and read once, by streaming.
      // Chunks of 64 KiB: a killed process loses at most the last few tens of
      // steps (the file is cut back to its last complete chunk).
      writer_(std::make_unique<McapWriter>(path, McapWriter::Compression::kNone, /*indexed=*/false, 64 * 1024)),
      encoder_(std::make_unique<CdrEncoder>()),
      channel_ids_(topics.size(), 0) {}

LoggingTransport::~LoggingTransport() = default;

std::shared_ptr<Channel> LoggingTransport::open_channel(const std::string& topic, const TopicType& type) {
  std::shared_ptr<Channel> inner = inner_->open_channel(topic, type);
  for (std::size_t i = 0; i < topics_.size(); ++i) {
    if (topics_[i] != topic) continue;
    if (channel_ids_[i] == 0) {
      const RecordedChannel c = recorded_channels({{topic, &type}}, {}, nullptr).front();
      auto schema = schema_ids_.find(c.schema_name);
      if (schema == schema_ids_.end())
        schema =
            schema_ids_.emplace(c.schema_name, writer_->add_schema(c.schema_name, c.schema_encoding, c.schema)).first;
      channel_ids_[i] = writer_->add_channel(schema->second, topic, c.message_encoding);
    }
    return std::make_shared<LoggedChannel>(std::move(inner), *this, i);
  }
  return inner;
}

void LoggingTransport::log(std::size_t channel, const TopicType& type, const void* sample) {
  if (!error_.empty()) return;
  if (writer_->failed()) {
    error_ = "the output log for the after-run observers: " + writer_->error();
    return;
  }
  const int64_t step = type.header(sample).step();
  const auto [data, size] = encoder_->encode(type, sample);
  const uint64_t time = static_cast<uint64_t>(step * period_ns_);
  writer_->add_message(channel_ids_[channel], static_cast<uint32_t>(step), time, time, data, size);
  writer_->boundary();
}

void LoggingTransport::finish(const RunOutcome& outcome) {
  inner_->finish(outcome);
  const std::string e = writer_->close();
  if (!e.empty() && error_.empty()) error_ = "the output log for the after-run observers: " + e;
}

}  // namespace sbw
