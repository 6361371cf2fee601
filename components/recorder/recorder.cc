#include "recorder/recorder.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <map>
#include <set>

#include "runtime/cdr_encoding.h"
#include "runtime/idl_sources.h"

namespace sbw {

void RecorderComponent::Params::validate(const ConfigLocation& where) const {
  try {
    McapWriter::compression_of(compression);
  } catch (const std::invalid_argument& e) {
    ConfigLocation at = where;
    at.path += ".compression";
    throw_config_error(at, e.what());
  }
}

RecorderComponent::RecorderComponent(std::string name, const Params& params, const BuildContext& ctx)
    : Component(std::move(name)), params_(params), period_ns_(ctx.period_ns) {
  if (!ctx.out_dir.empty())
    path_ =
        ctx.out_dir + "/" + (params.file.empty() ? "recording." + std::string(name_of(params.format)) : params.file);
  std::vector<PublishedTopic> chosen;
  if (params.topics.empty()) {
    chosen = ctx.topics;
  } else {
    for (std::size_t i = 0; i < params.topics.size(); ++i) {
      const std::string& topic = params.topics[i];
      const PublishedTopic* found = nullptr;
      for (const PublishedTopic& p : ctx.topics)
        if (p.topic == topic) found = &p;
      if (found == nullptr) {
        std::vector<std::string> names;
        for (const PublishedTopic& p : ctx.topics) names.push_back(p.topic);
        ConfigLocation at = ctx.where;
        at.path += fmt::format(".topics[{}]", i);
        throw_config_error(
            at, fmt::format("no component publishes topic '{}' (published: {})", topic, fmt::join(names, ", ")));
      }
      for (const PublishedTopic& p : chosen)
        if (p.topic == topic) {
          ConfigLocation at = ctx.where;
          at.path += fmt::format(".topics[{}]", i);
          throw_config_error(at, fmt::format("topic '{}' is listed twice", topic));
        }
      chosen.push_back(*found);
    }
  }
  // Column names: the field name, or TOPIC.FIELD where two recorded topics share it.
  std::map<std::string, int> uses;
  for (const PublishedTopic& p : chosen)
    for (const std::string& f : p.type->fields()) ++uses[f];
  columns_.push_back("t");
  for (const PublishedTopic& p : chosen) {
    recorded_.push_back(&declare_input(p.topic, *p.type, Delay::kSameStep));
    for (const std::string& f : p.type->fields()) columns_.push_back(uses[f] > 1 ? p.topic + "." + f : f);
  }
  faults_ = ctx.faults;
  if (faults_) {
    for (InputPortBase* in : recorded_) {
      const std::vector<const FaultInstance*> on = faults_->deliveries_on(in->topic());
      if (on.empty()) continue;
      Delivered d{in, std::make_unique<DeliveryChain>(in->type()), {}};
      bool whole = false;
      std::set<std::size_t> fields;
      for (const FaultInstance* f : on) {
        d.chain->add(f->name(), faults_->manipulator(*f, in->type()));
        if (f->category() == FaultCategory::kCommunication)
          whole = true;
        else
          fields.insert(static_cast<std::size_t>(in->type().field_index(f->field)));
      }
      for (std::size_t i = 0; i < in->type().fields().size(); ++i)
        if (whole || fields.count(i)) {
          d.fields.push_back(i);
          columns_.push_back(in->topic() + ".delivered." + in->type().fields()[i]);
        }
      delivered_.push_back(std::move(d));
    }
    for (const FaultInstance& f : faults_->faults()) {
      columns_.push_back(f.name() + ".active");
      if (f.schedule.is_ramp()) columns_.push_back(f.name() + ".level");
    }
  }
  row_.resize(columns_.size());
  if (auto it = ctx.files.find("live"); it != ctx.files.end()) live_endpoint_ = it->second;
  reset();
}

RecorderComponent::~RecorderComponent() { finish(); }

void RecorderComponent::reset() {
  for (Delivered& d : delivered_) d.chain->reset();
  rows_ = 0;
  finished_ = false;
  write_error_.clear();
}

void RecorderComponent::start() {
  if (path_.empty()) return;
  writer_.reset();  // closes an earlier run's file first
  mcap_.reset();
  if (params_.format == Params::Format::kMcap)
    open_mcap();
  else
    writer_ = std::make_unique<CsvWriter>(path_, fmt::format("{}", fmt::join(columns_, ",")), columns_.size());
  if (!live_endpoint_.empty() && !live_) open_live(live_endpoint_);
}

std::vector<RecordedChannel> RecorderComponent::channels() const {
  std::vector<std::pair<std::string, const TopicType*>> topics, delivered;
  for (const InputPortBase* in : recorded_) topics.emplace_back(in->topic(), &in->type());
  for (const Delivered& d : delivered_) delivered.emplace_back(d.input->topic(), &d.input->type());
  return recorded_channels(topics, delivered, faults_.get());
}

void RecorderComponent::open_mcap() {
  mcap_ = std::make_unique<McapWriter>(path_, McapWriter::compression_of(params_.compression), params_.index);
  std::map<std::string, uint16_t> schemas;  // schema name -> id
  mcap_channels_.clear();
  for (const RecordedChannel& c : channels()) {
    auto it = schemas.find(c.schema_name);
    const uint16_t schema = it != schemas.end() ? it->second
                                                : schemas[c.schema_name] =
                                                      mcap_->add_schema(c.schema_name, c.schema_encoding, c.schema);
    mcap_channels_.push_back(mcap_->add_channel(schema, c.topic, c.message_encoding));
  }
}

void RecorderComponent::open_live(const std::string& endpoint) {
  std::string address;
  uint16_t port = 0;
  parse_live_endpoint(endpoint, address, port);
  std::vector<LiveChannel> live;
  const std::vector<RecordedChannel> list = channels();
  for (std::size_t i = 0; i < list.size(); ++i) {
    const RecordedChannel& c = list[i];
    live.push_back(
        {static_cast<uint32_t>(i + 1), c.topic, c.message_encoding, c.schema_name, c.schema, c.schema_encoding});
  }
  live_ = std::make_unique<LiveServer>(address, port, "sbw " + name(), std::move(live));
  spdlog::info("[{}] live view (Foxglove WebSocket) on ws://{}:{}", name(), address, live_->port());
}

// The step's messages: every recorded topic, the delivered ones (unless
// dropped), the faults; into the MCAP file and to the live view's clients.
void RecorderComponent::emit_messages(const StepContext& ctx, const std::vector<const void*>& delivered) {
  const bool to_live = live_ && live_->has_subscribers() && live_due();
  if (!mcap_ && !to_live) return;
  const uint64_t time = static_cast<uint64_t>(ctx.step * period_ns_);
  const uint32_t sequence = static_cast<uint32_t>(ctx.step);
  auto send = [&](std::size_t channel, const char* data, std::size_t size) {
    if (mcap_) mcap_->add_message(mcap_channels_[channel], sequence, time, time, data, size);
    if (to_live) live_->publish(static_cast<uint32_t>(channel + 1), time, data, size);
  };
  auto encoded = [&](std::size_t channel, const TopicType& type, const void* sample) {
    const auto [data, size] = encoder_.encode(type, sample);
    send(channel, data, size);
  };
  std::size_t channel = 0;
  for (const InputPortBase* in : recorded_) encoded(channel++, in->type(), in->current());
  for (std::size_t i = 0; i < delivered_.size(); ++i, ++channel)
    if (delivered[i] != nullptr) encoded(channel, delivered_[i].input->type(), delivered[i]);
  if (faults_ && !faults_->faults().empty()) {
    faults_message(*faults_, ctx.step, json_);
    send(channel, json_.data(), json_.size());
  }
  if (mcap_) mcap_->boundary();
}

// The live view gets a step at most every live_interval of wall time: a
// lockstep run goes far faster than anyone watches, and a real-time loop
// must not pay a message per topic per millisecond for it.
bool RecorderComponent::live_due() {
  const auto now = std::chrono::steady_clock::now();
  if (now - last_live_ < live_interval_) return false;
  last_live_ = now;
  return true;
}

StepStatus RecorderComponent::step(const StepContext& ctx) {
  if (mcap_ || (live_ && !writer_)) {
    if (mcap_ && mcap_->failed()) return StepStatus::failed("recording: " + mcap_->error());
    if (mcap_) ++rows_;
    std::vector<const void*>& got = delivered_samples_;
    got.resize(delivered_.size());
    for (std::size_t i = 0; i < delivered_.size(); ++i) {
      const void* produced = delivered_[i].input->current();
      got[i] = delivered_[i].chain->deliver(produced, delivered_[i].input->type().header(produced).step());
    }
    emit_messages(ctx, got);
    return StepStatus::ok();
  }
  if (!writer_) return StepStatus::ok();
  // The first write error (a full disk) ends the run here, the file cut back
  // to its last complete row, rather than a recording with a gap.
  if (writer_->failed()) return StepStatus::failed("recording: " + writer_->error());
  ++rows_;
  double* out = row_.data();
  *out++ = ctx.time;
  for (const InputPortBase* in : recorded_) {
    in->type().values(in->current(), out);
    out += in->type().fields().size();
  }
  delivered_samples_.resize(delivered_.size());
  for (std::size_t k = 0; k < delivered_.size(); ++k) {
    Delivered& d = delivered_[k];
    const TopicType& type = d.input->type();
    const void* produced = d.input->current();
    const void* got = d.chain->deliver(produced, type.header(produced).step());
    delivered_samples_[k] = got;
    for (std::size_t i : d.fields) *out++ = got != nullptr ? type.value(got, i) : 0.0;
  }
  if (faults_)
    for (const FaultInstance& f : faults_->faults()) {
      *out++ = f.schedule.active(ctx.step) ? 1.0 : 0.0;
      if (f.schedule.is_ramp()) *out++ = f.schedule.level(ctx.step);
    }
  writer_->add_row(row_.data());
  if (live_) emit_messages(ctx, delivered_samples_);
  return StepStatus::ok();
}

StepStatus RecorderComponent::finish() {
  if (finished_) return write_error_.empty() ? StepStatus::ok() : StepStatus::failed(write_error_);
  finished_ = true;
  if (writer_) {
    const std::string error = writer_->close();
    if (!error.empty()) write_error_ = "recording: " + error;
    rows_ = writer_->rows_written();
  }
  if (mcap_) {
    const std::string error = mcap_->close();
    if (!error.empty()) {
      write_error_ = "recording: " + error;
      // Only complete chunks stay, and a chunk holds whole steps.
      const int64_t last = mcap_->last_time_written();
      rows_ = std::min<int64_t>(rows_, last < 0 ? 0 : last / period_ns_ + 1);
    }
  }
  return write_error_.empty() ? StepStatus::ok() : StepStatus::failed(write_error_);
}

void RecorderComponent::write_results(RunResults& results) const {
  RecordingResult r;
  r.path = path_;
  r.format = name_of(params_.format);
  r.rows = rows_;
  results.recording = r;
}

}  // namespace sbw
