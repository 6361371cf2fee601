#include "recorder/recorder.h"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

namespace sbw {

RecorderComponent::RecorderComponent(std::string name, const Params& params, const BuildContext& ctx)
    : Component(std::move(name)), params_(params) {
  declare(reference_, "reference");
  declare(plant_state_, "plant_state");
  declare(measurement_, "measurement");
  declare(estimate_, "estimate");
  declare(command_, "command");
  declare(actuation_, "actuation");
  const std::string head = header();
  columns_ = static_cast<std::size_t>(std::count(head.begin(), head.end(), ',')) + 1;
  if (columns_ > kMaxColumns) throw std::logic_error("recorder: more columns than kMaxColumns");
  if (!ctx.out_dir.empty()) {
    path_ = ctx.out_dir + "/" + params.file;
    writer_ = std::make_unique<CsvWriter>(path_, head, columns_);
  }
}

RecorderComponent::~RecorderComponent() { finish(); }

std::string RecorderComponent::header() const {
  std::string h = "t,chi_1";
  auto add = [&h](const char* name, int index, double) {
    h += ',';
    h += field_name(name, index);
  };
  visit_fields(reference_.get(), add);
  visit_fields(plant_state_.get(), add);
  visit_fields(measurement_.get(), add);
  visit_fields(estimate_.get(), add);
  visit_fields(command_.get(), add);
  visit_fields(actuation_.get(), add);
  return h;
}

StepStatus RecorderComponent::step(const StepContext& ctx) {
  const msg::Reference& ref = reference_.get();
  const msg::PlantState& x = plant_state_.get();
  const double y = measurement_.get().y();
  const double chi_1 = y - ref.y_d();
  stats_.add(ctx.time, ctx.period, chi_1, ref.mu(), x.delta_f() - ref.y_d(), command_.get().u_m(), params_.rho_min,
             params_.rho_max, params_.settle_time);
  // Real-time mode stamps publication times: end-to-end latency of this step's
  // sensor sample to its applied torque (both from step k, same host clock).
  const msg::SampleHeader& sensed = measurement_.get().header();
  const msg::SampleHeader& applied = actuation_.get().header();
  if (sensed.publish_time_ns() > 0 && applied.publish_time_ns() > 0 && sensed.step() == ctx.step &&
      applied.step() == ctx.step)
    stats_.latency_us.push_back(static_cast<float>(applied.publish_time_ns() - sensed.publish_time_ns()) * 1e-3f);
  if (!writer_) return StepStatus::ok();

  std::size_t i = 0;
  row_[i++] = ctx.time;
  row_[i++] = chi_1;
  auto add = [this, &i](const char*, int, double v) { row_[i++] = v; };
  visit_fields(ref, add);
  visit_fields(x, add);
  visit_fields(measurement_.get(), add);
  visit_fields(estimate_.get(), add);
  visit_fields(command_.get(), add);
  visit_fields(actuation_.get(), add);
  writer_->add_row(row_.data());
  return StepStatus::ok();
}

void RecorderComponent::finish() {
  if (finished_) return;
  finished_ = true;
  stats_.finalize();
  if (writer_) write_error_ = writer_->close();
}

}  // namespace sbw
