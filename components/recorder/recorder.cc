#include "recorder/recorder.h"

#include <fmt/format.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <stdexcept>

namespace sbw {
namespace {
constexpr std::size_t kFlushBytes = 1 << 20;
}

RecorderComponent::RecorderComponent(std::string name, const Params& params, const BuildContext& ctx)
    : Component(std::move(name)), params_(params) {
  declare(reference_, "reference");
  declare(plant_state_, "plant_state");
  declare(measurement_, "measurement");
  declare(estimate_, "estimate");
  declare(command_, "command");
  declare(actuation_, "actuation");
  if (!ctx.out_dir.empty()) {
    path_ = ctx.out_dir + "/" + params.file;
    file_ = std::fopen(path_.c_str(), "wb");
    if (file_ == nullptr)
      throw std::runtime_error(fmt::format("recorder: cannot create '{}': {}", path_, std::strerror(errno)));
    buffer_.reserve(kFlushBytes + 4096);
    write_header();
  }
}

RecorderComponent::~RecorderComponent() { finish(); }

void RecorderComponent::write_header() {
  buffer_ += "t,chi_1";
  auto add = [this](const char* name, int index, double) {
    buffer_ += ',';
    buffer_ += field_name(name, index);
  };
  visit_fields(reference_.get(), add);
  visit_fields(plant_state_.get(), add);
  visit_fields(measurement_.get(), add);
  visit_fields(estimate_.get(), add);
  visit_fields(command_.get(), add);
  visit_fields(actuation_.get(), add);
  buffer_ += '\n';
}

StepStatus RecorderComponent::step(const StepContext& ctx) {
  const msg::Reference& ref = reference_.get();
  const msg::PlantState& x = plant_state_.get();
  const double y = measurement_.get().y();
  const double chi_1 = y - ref.y_d();
  stats_.add(ctx.time, chi_1, ref.mu(), x.delta_f() - ref.y_d(), command_.get().u_m(), params_.rho_min,
             params_.rho_max, params_.settle_time);
  if (file_ == nullptr) return StepStatus::ok();

  append_number(ctx.time);
  buffer_ += ',';
  append_number(chi_1);
  auto add = [this](const char*, int, double v) {
    buffer_ += ',';
    append_number(v);
  };
  visit_fields(ref, add);
  visit_fields(x, add);
  visit_fields(measurement_.get(), add);
  visit_fields(estimate_.get(), add);
  visit_fields(command_.get(), add);
  visit_fields(actuation_.get(), add);
  buffer_ += '\n';
  if (buffer_.size() >= kFlushBytes) flush();
  return StepStatus::ok();
}

void RecorderComponent::append_number(double v) {
  // std::to_chars without a format: the shortest text that reads back as
  // exactly v (about 5x faster than a format string).
  char text[32];
  const auto result = std::to_chars(text, text + sizeof text, v);
  buffer_.append(text, result.ptr);
}

void RecorderComponent::flush() {
  if (file_ == nullptr || buffer_.empty()) return;
  std::fwrite(buffer_.data(), 1, buffer_.size(), file_);
  buffer_.clear();
}

void RecorderComponent::finish() {
  if (finished_) return;
  finished_ = true;
  stats_.finalize();
  flush();
  if (file_ != nullptr) {
    std::fclose(file_);
    file_ = nullptr;
  }
}

}  // namespace sbw
