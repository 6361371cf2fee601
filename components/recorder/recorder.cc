#include "recorder/recorder.h"

#include <fmt/format.h>

#include <map>
#include <set>

namespace sbw {

RecorderComponent::RecorderComponent(std::string name, const Params& params, const BuildContext& ctx)
    : Component(std::move(name)), params_(params) {
  // While the deployment's topics are being collected, a recorder reads nothing.
  if (!ctx.topics_known) return;
  if (!ctx.out_dir.empty()) path_ = ctx.out_dir + "/" + params.file;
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
  writer_ = std::make_unique<CsvWriter>(path_, fmt::format("{}", fmt::join(columns_, ",")), columns_.size());
}

StepStatus RecorderComponent::step(const StepContext& ctx) {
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
  return write_error_.empty() ? StepStatus::ok() : StepStatus::failed(write_error_);
}

void RecorderComponent::write_results(RunResults& results) const {
  RecordingResult r;
  r.path = path_;
  r.rows = rows_;
  results.recording = r;
}

}  // namespace sbw
