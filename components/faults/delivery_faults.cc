#include "faults/delivery_faults.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>

#include "faults/fault_random.h"

namespace sbw::faults {

FieldFault::FieldFault(const DeliveryContext& c, bool sees_healthy)
    : c_(c),
      sees_healthy_(sees_healthy),
      offset_(c.type->double_offset(static_cast<std::size_t>(c.field))),
      copy_(c.type->create()) {}
FieldFault::~FieldFault() { c_.type->destroy(copy_); }

const void* FieldFault::deliver(const void* produced, int64_t step) {
  const auto field = static_cast<std::size_t>(c_.field);
  const double level = c_.schedule->level(step);
  auto read = [&](const void* s) {
    return offset_ >= 0 ? *reinterpret_cast<const double*>(static_cast<const char*>(s) + offset_)
                        : c_.type->value(s, field);
  };
  if (level == 0.0) {
    if (sees_healthy_) healthy(read(produced));
    return produced;
  }
  const double v = read(produced);
  double out;
  DeliveryMemo* memo = sees_healthy_ ? nullptr : c_.memo.get();
  if (memo != nullptr && memo->step == step && memo->in == v) {
    out = memo->out;
  } else {
    out = change(v, step, level);
    if (memo != nullptr) *memo = {step, v, out};
  }
  c_.type->copy(produced, copy_);
  if (offset_ >= 0)
    *reinterpret_cast<double*>(static_cast<char*>(copy_) + offset_) = out;
  else
    c_.type->set_value(copy_, field, out);
  count();
  return copy_;
}

double FieldFault::since_onset(int64_t step) const {
  return static_cast<double>(step - c_.schedule->onset(step)) * c_.period;
}

double SensorScale::change(double v, int64_t, double level) { return v * blend(1.0, p_.factor, level); }

double SensorNoise::change(double v, int64_t step, double level) {
  return v + level * p_.std * gaussian(context().seed, step);
}

double SensorFreeze::change(double v, int64_t, double level) {
  if (!have_) healthy(v);  // frozen from the very first sample
  return blend(v, last_, level);
}

double SensorSpike::change(double v, int64_t step, double level) {
  if (uniform(context().seed, step, 3) >= p_.probability) return v;
  const double sign = uniform(context().seed, step, 4) < 0.5 ? -1.0 : 1.0;
  return v + level * sign * p_.amplitude;
}

double SensorQuantization::change(double v, int64_t, double level) {
  return blend(v, p_.resolution * std::round(v / p_.resolution), level);
}

// --- communication ----------------------------------------------------------------

const void* CommunicationDrop::deliver(const void* produced, int64_t step) {
  if (!c_.schedule->active(step)) return produced;
  if (p_.probability < 1.0 && uniform(c_.seed, step, 5) >= p_.probability) return produced;
  count();
  return nullptr;
}

SampleHistory::~SampleHistory() { clear(); }

void SampleHistory::push(const void* sample, int64_t step) {
  void* slot;
  if (kept_.size() == depth_) {
    slot = kept_.front().second;
    kept_.pop_front();
  } else if (!spare_.empty()) {
    slot = spare_.back();
    spare_.pop_back();
  } else {
    slot = type_.create();
  }
  type_.copy(sample, slot);
  kept_.emplace_back(step, slot);
}

const void* SampleHistory::at_or_oldest(int64_t step) const {
  for (const auto& [s, sample] : kept_)
    if (s == step) return sample;
  return kept_.empty() ? nullptr : kept_.front().second;
}

void SampleHistory::clear() {
  for (auto& [s, sample] : kept_) spare_.push_back(sample);
  kept_.clear();
  for (void* s : spare_) type_.destroy(s);
  spare_.clear();
}

const void* CommunicationDelay::deliver(const void* produced, int64_t step) {
  // Only samples a window will want are kept: those of the n steps before an active step.
  if (c_.schedule->active_within(step, step + p_.steps)) history_.push(produced, step);
  if (!c_.schedule->active(step)) return produced;
  count();
  return history_.at_or_oldest(step - p_.steps);
}

const void* CommunicationDuplicate::deliver(const void* produced, int64_t step) {
  if (c_.schedule->active(step)) count();  // the second copy, discarded by the step-indexed receiver
  return produced;
}

CommunicationStale::CommunicationStale(const Params& p, const DeliveryContext& c)
    : p_(p), c_(c), history_(*c.type, static_cast<std::size_t>(p.age) + 1), stale_(c.type->create()) {}

CommunicationStale::~CommunicationStale() { c_.type->destroy(stale_); }

void CommunicationStale::reset() {
  clear_events();
  history_.clear();
  window_ = -1;
}

const void* CommunicationStale::deliver(const void* produced, int64_t step) {
  if (!c_.schedule->active(step)) {
    history_.push(produced, step);
    return produced;
  }
  const int64_t onset = c_.schedule->onset(step);
  if (onset != window_) {  // a new window: take the sample of onset - age (or the oldest kept)
    if (step == onset) history_.push(produced, step);
    const void* s = history_.at_or_oldest(onset - p_.age);
    c_.type->copy(s != nullptr ? s : produced, stale_);
    window_ = onset;
  }
  count();
  return stale_;
}

void CommunicationCorrupt::Params::validate(const ConfigLocation& where) const {
  if (field.empty()) throw_config_error(where, "field: required (the field to corrupt)");
  if (bit > 63) throw_config_error(where, fmt::format("bit must be in [0, 63], got {}", bit));
}

CommunicationCorrupt::CommunicationCorrupt(const Params& p, const DeliveryContext& c)
    : p_(p), c_(c), field_(c.type->field_index(p.field)), copy_(c.type->create()) {
  if (field_ < 0) {
    c.type->destroy(copy_);
    ConfigLocation at = c.where;
    at.path += ".field";
    throw_config_error(at, fmt::format("topic type {} has no field '{}' (fields: {})", c.type->name(), p.field,
                                       fmt::join(c.type->fields(), ", ")));
  }
}

CommunicationCorrupt::~CommunicationCorrupt() { c_.type->destroy(copy_); }

const void* CommunicationCorrupt::deliver(const void* produced, int64_t step) {
  if (!c_.schedule->active(step)) return produced;
  count();
  const auto field = static_cast<std::size_t>(field_);
  double v = c_.type->value(produced, field);
  if (p_.mode == Params::Mode::kNan) {
    v = std::nan("");
  } else {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    bits ^= uint64_t{1} << p_.bit;
    std::memcpy(&v, &bits, sizeof v);
  }
  if (!std::isfinite(v)) return nullptr;  // the receiver rejects a non-finite sample
  c_.type->copy(produced, copy_);
  c_.type->set_value(copy_, field, v);
  return copy_;
}

const void* CommunicationReorder::deliver(const void* produced, int64_t step) {
  if (!c_.schedule->active(step)) return produced;
  if ((step - c_.schedule->onset(step)) % 2 != 0) return produced;
  count();
  return nullptr;  // this one arrives after the next: the consumer still has the previous sample
}

}  // namespace sbw::faults
