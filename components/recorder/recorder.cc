#include "recorder/recorder.h"

#include <fmt/format.h>

#include <map>
#include <set>

#include "runtime/cdr_encoding.h"
#include "runtime/idl_sources.h"

namespace sbw {

void RecorderComponent::Params::validate(const ConfigLocation& where) const {
  if (format != "csv" && format != "mcap") {
    ConfigLocation at = where;
    at.path += ".format";
    throw_config_error(at, fmt::format("unknown format '{}' (csv, mcap)", format));
  }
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
  // While the deployment's topics are being collected, a recorder reads nothing.
  if (!ctx.topics_known) return;
  if (!ctx.out_dir.empty())
    path_ = ctx.out_dir + "/" + (params.file.empty() ? "recording." + params.format : params.file);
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
        throw_config_error(at, fmt::format("no component publishes topic '{}' (published: {})", topic,
                                           fmt::join(names, ", ")));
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
        if (f->category() == FaultCategory::kCommunication) whole = true;
        else fields.insert(static_cast<std::size_t>(in->type().field_index(f->field)));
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
  reset();
}

RecorderComponent::~RecorderComponent() { finish(); }

void RecorderComponent::reset() {
  for (Delivered& d : delivered_) d.chain->reset();
  rows_ = 0;
  finished_ = false;
  write_error_.clear();
  if (path_.empty()) return;
  writer_.reset();  // closes an earlier file first
  mcap_.reset();
  if (params_.format == "mcap") {
    open_mcap();
    return;
  }
  writer_ = std::make_unique<CsvWriter>(path_, fmt::format("{}", fmt::join(columns_, ",")), columns_.size());
}

void RecorderComponent::open_mcap() {
  mcap_ = std::make_unique<McapWriter>(path_, McapWriter::compression_of(params_.compression), params_.index);
  std::map<std::string, uint16_t> schemas;  // IDL type name -> schema id
  auto schema_of = [&](const TopicType& type) {
    auto it = schemas.find(type.idl_name());
    if (it != schemas.end()) return it->second;
    const std::string idl = idl_schema_for(type.idl_name());
    if (idl.empty()) throw std::runtime_error("recording: no IDL text is registered for " + type.idl_name());
    return schemas[type.idl_name()] = mcap_->add_schema(type.idl_name(), "omgidl", idl);
  };
  topic_channels_.clear();
  delivered_channels_.clear();
  std::size_t largest = 0;
  for (const InputPortBase* in : recorded_) {
    topic_channels_.push_back(mcap_->add_channel(schema_of(in->type()), in->topic(), "cdr"));
    largest = std::max(largest, max_encoded_cdr_size(in->type()));
  }
  for (const Delivered& d : delivered_)
    delivered_channels_.push_back(mcap_->add_channel(schema_of(d.input->type()), d.input->topic() + ".delivered", "cdr"));
  faults_channel_ = 0;
  if (faults_ && !faults_->faults().empty()) {
    std::string properties;
    for (const FaultInstance& f : faults_->faults()) {
      properties += fmt::format("{}\"{}.active\":{{\"type\":\"number\"}}", properties.empty() ? "" : ",", f.name());
      if (f.schedule.is_ramp()) properties += fmt::format(",\"{}.level\":{{\"type\":\"number\"}}", f.name());
    }
    const uint16_t schema =
        mcap_->add_schema("sbw.faults", "jsonschema", "{\"type\":\"object\",\"properties\":{" + properties + "}}");
    faults_channel_ = mcap_->add_channel(schema, "faults", "json");
  }
  cdr_.resize(largest);
}

// One message per recorded topic, per delivered topic (unless dropped) and for the faults.
void RecorderComponent::step_mcap(const StepContext& ctx, const std::vector<const void*>& delivered) {
  const uint64_t time = static_cast<uint64_t>(ctx.step * period_ns_);
  const uint32_t sequence = static_cast<uint32_t>(ctx.step);
  auto add = [&](uint16_t channel, const TopicType& type, const void* sample) {
    const std::size_t n = encode_cdr(type, sample, cdr_.data(), cdr_.size());
    mcap_->add_message(channel, sequence, time, time, cdr_.data(), n);
  };
  for (std::size_t i = 0; i < recorded_.size(); ++i) add(topic_channels_[i], recorded_[i]->type(), recorded_[i]->current());
  for (std::size_t i = 0; i < delivered_.size(); ++i)
    if (delivered[i] != nullptr) add(delivered_channels_[i], delivered_[i].input->type(), delivered[i]);
  if (faults_channel_ != 0) {
    json_ = "{";
    for (const FaultInstance& f : faults_->faults()) {
      if (json_.size() > 1) json_ += ',';
      json_ += fmt::format("\"{}.active\":{}", f.name(), f.schedule.active(ctx.step) ? 1 : 0);
      if (f.schedule.is_ramp()) {
        json_ += fmt::format(",\"{}.level\":", f.name());
        CsvWriter::append_number(json_, f.schedule.level(ctx.step));
      }
    }
    json_ += '}';
    mcap_->add_message(faults_channel_, sequence, time, time, json_.data(), json_.size());
  }
  mcap_->boundary();
}

StepStatus RecorderComponent::step(const StepContext& ctx) {
  if (mcap_) {
    if (mcap_->failed()) return StepStatus::failed("recording: " + mcap_->error());
    ++rows_;
    std::vector<const void*>& got = delivered_samples_;
    got.resize(delivered_.size());
    for (std::size_t i = 0; i < delivered_.size(); ++i) {
      const void* produced = delivered_[i].input->current();
      got[i] = delivered_[i].chain->deliver(produced, delivered_[i].input->type().header(produced).step());
    }
    step_mcap(ctx, got);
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
  for (Delivered& d : delivered_) {
    const TopicType& type = d.input->type();
    const void* produced = d.input->current();
    const void* got = d.chain->deliver(produced, type.header(produced).step());
    for (std::size_t i : d.fields) *out++ = got != nullptr ? type.value(got, i) : 0.0;
  }
  if (faults_)
    for (const FaultInstance& f : faults_->faults()) {
      *out++ = f.schedule.active(ctx.step) ? 1.0 : 0.0;
      if (f.schedule.is_ramp()) *out++ = f.schedule.level(ctx.step);
    }
  writer_->add_row(row_.data());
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
  r.format = params_.format;
  r.rows = rows_;
  results.recording = r;
}

}  // namespace sbw
