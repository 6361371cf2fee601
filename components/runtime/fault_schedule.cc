#include "runtime/fault_schedule.h"
#include "runtime/step_time.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "runtime/rng.h"

namespace sbw {
namespace {

// Seconds to a whole number of steps; throws at `key` below `where` otherwise.
int64_t to_steps(double seconds, int64_t period_ns, const ConfigLocation& where, const char* key) {
  const double steps = seconds * 1e9 / static_cast<double>(period_ns);
  const int64_t whole = std::llround(steps);
  if (std::fabs(steps - static_cast<double>(whole)) > 1e-6) {
    ConfigLocation at = where;
    at.path += std::string(".") + key;
    throw_config_error(
        at, fmt::format("must be a whole number of periods ({} s), got {} s", seconds_of_ns(period_ns), seconds));
  }
  return whole;
}

[[noreturn]] void after_the_end(const ConfigLocation& where, const char* key, int64_t begin, int64_t steps,
                                int64_t period_ns) {
  ConfigLocation at = where;
  at.path += std::string(".") + key;
  throw_config_error(at, fmt::format("starts at {} s, at or after the end of the run ({} s)",
                                     seconds_of_ns(begin * period_ns), seconds_of_ns(steps * period_ns)));
}

}  // namespace

ScheduleSpec ScheduleSpec::parse(const YAML::Node& node, const ConfigLocation& where) {
  static const std::set<std::string> kForms = {"once", "periodic", "random", "ramp"};
  if (!node.IsDefined() || !node.IsMap() || node.size() == 0)
    throw_config_error(where, "must be a mapping with exactly one of: once, periodic, random, ramp");
  if (node.size() != 1) {
    // Name what is wrong: a key that is no schedule, or two schedules.
    std::vector<std::string> forms;
    for (const auto& kv : node) {
      const std::string key = kv.first.as<std::string>();
      if (!kForms.count(key))
        throw_config_error(where.child(key, kv.second, kv.first),
                           "unknown key (a schedule is exactly one of: once, periodic, random, ramp)");
      forms.push_back(key);
    }
    throw_config_error(where, fmt::format("has {}: a schedule is exactly one of: once, periodic, random, ramp",
                                          fmt::join(forms, " and ")));
  }
  const std::string form = node.begin()->first.as<std::string>();
  const YAML::Node body = node.begin()->second;
  const ConfigLocation at = where.child(form, body, node.begin()->first);
  ScheduleSpec s;
  ParamReader r(body, at);
  if (form == "once") {
    s.form = Form::kOnce;
    s.once.visit(r);
  } else if (form == "periodic") {
    s.form = Form::kPeriodic;
    s.periodic.visit(r);
  } else if (form == "random") {
    s.form = Form::kRandom;
    s.random.visit(r);
  } else if (form == "ramp") {
    s.form = Form::kRamp;
    s.ramp.visit(r);
  } else {
    throw_config_error(at, "unknown schedule (known: once, periodic, random, ramp)");
  }
  r.finish();
  return s;
}

void ScheduleSpec::write(ParamWriter& w) const {
  switch (form) {
    case Form::kOnce:
      w("once", once);
      break;
    case Form::kPeriodic:
      w("periodic", periodic);
      break;
    case Form::kRandom:
      w("random", random);
      break;
    case Form::kRamp:
      w("ramp", ramp);
      break;
  }
}

FaultSchedule::FaultSchedule(const ScheduleSpec& spec, int64_t period_ns, int64_t steps, uint64_t seed,
                             const ConfigLocation& where)
    : steps_(steps) {
  using Form = ScheduleSpec::Form;
  const double period_s = static_cast<double>(period_ns) * 1e-9;
  switch (spec.form) {
    case Form::kOnce: {
      const ConfigLocation& at = where;
      const int64_t begin = to_steps(spec.once.start, period_ns, at, "once.start");
      if (begin >= steps) after_the_end(at, "once.start", begin, steps, period_ns);
      int64_t end = steps;
      if (spec.once.duration >= 0) {
        const int64_t length = to_steps(spec.once.duration, period_ns, at, "once.duration");
        if (length < 1) throw_config_error(at, "once.duration: must be at least one period (or absent: to the end)");
        end = std::min(steps, begin + length);
      }
      windows_.push_back({begin, end});
      break;
    }
    case Form::kPeriodic: {
      period_ = to_steps(spec.periodic.period, period_ns, where, "periodic.period");
      phase_ = to_steps(spec.periodic.phase, period_ns, where, "periodic.phase");
      const double on = spec.periodic.duty * static_cast<double>(period_);
      on_ = std::llround(on);
      if (std::fabs(on - static_cast<double>(on_)) > 1e-6 || on_ < 1)
        throw_config_error(where,
                           fmt::format("periodic: duty x period must be a whole number of periods (at least one), "
                                       "got {} x {} s",
                                       spec.periodic.duty, spec.periodic.period));
      periodic_ = true;  // (a short run may see none of its windows: not an error)
      break;
    }
    case Form::kRandom: {
      const int64_t begin = to_steps(spec.random.start, period_ns, where, "random.start");
      if (begin >= steps) after_the_end(where, "random.start", begin, steps, period_ns);
      const int64_t end =
          spec.random.end < 0 ? steps : std::min(steps, to_steps(spec.random.end, period_ns, where, "random.end"));
      Rng rng(seed);
      // Poisson onsets: exponential gaps of mean 1/rate; exponential durations.
      double t = static_cast<double>(begin) * period_s;
      for (;;) {
        t += -std::log(rng.uniform()) / spec.random.rate;
        const int64_t onset = std::llround(t / period_s);
        if (onset >= end) break;
        const int64_t length =
            std::max<int64_t>(1, std::llround(-std::log(rng.uniform()) * spec.random.mean_duration / period_s));
        const int64_t stop = std::min(end, onset + length);
        if (!windows_.empty() && onset <= windows_.back().end)
          windows_.back().end = std::max(windows_.back().end, stop);  // overlapping events merge
        else
          windows_.push_back({onset, stop});
      }
      break;
    }
    case Form::kRamp: {
      const int64_t begin = to_steps(spec.ramp.start, period_ns, where, "ramp.start");
      if (begin >= steps) after_the_end(where, "ramp.start", begin, steps, period_ns);
      ramp_steps_ = to_steps(spec.ramp.duration, period_ns, where, "ramp.duration");
      if (ramp_steps_ < 1) throw_config_error(where, "ramp.duration: must be at least one period");
      int64_t end = steps;
      if (spec.ramp.plateau >= 0)
        end = std::min(steps, begin + ramp_steps_ + to_steps(spec.ramp.plateau, period_ns, where, "ramp.plateau"));
      windows_.push_back({begin, end});
      ramp_ = true;
      break;
    }
  }
}

const FaultSchedule::Window* FaultSchedule::window_at(int64_t k) const {
  if (windows_.size() == 1) return (k >= windows_[0].begin && k < windows_[0].end) ? &windows_[0] : nullptr;
  // Windows are few and sorted: the first that ends after k.
  auto it =
      std::upper_bound(windows_.begin(), windows_.end(), k, [](int64_t step, const Window& w) { return step < w.end; });
  if (it == windows_.end() || k < it->begin) return nullptr;
  return &*it;
}

bool FaultSchedule::active(int64_t k) const {
  if (k < 0 || k >= steps_) return false;
  if (periodic_) {
    int64_t r = (k - phase_) % period_;  // one division: the hot path of a periodic fault
    if (r < 0) r += period_;
    return r < on_;
  }
  return window_at(k) != nullptr;
}

bool FaultSchedule::active_within(int64_t from, int64_t to) const {
  from = std::max<int64_t>(from, 0);
  to = std::min<int64_t>(to, steps_ - 1);
  if (from > to) return false;
  if (periodic_) {
    const int64_t r = ((from - phase_) % period_ + period_) % period_;
    return r < on_ || from + (period_ - r) <= to;  // active now, or the next window starts in time
  }
  for (const Window& w : windows_)
    if (w.begin <= to && w.end > from) return true;
  return false;
}

double FaultSchedule::compute_level(int64_t k) const {
  cached_step_ = k;
  if (!active(k)) return cached_level_ = 0.0;
  if (!ramp_) return cached_level_ = 1.0;
  const int64_t since = k - windows_.front().begin + 1;
  return cached_level_ = since >= ramp_steps_ ? 1.0 : static_cast<double>(since) / static_cast<double>(ramp_steps_);
}

int64_t FaultSchedule::onset(int64_t k) const {
  if (!active(k)) return k;
  if (periodic_) return k - ((k - phase_) % period_ + period_) % period_;
  return window_at(k)->begin;
}

int64_t FaultSchedule::active_steps() const {
  if (!periodic_) {
    int64_t n = 0;
    for (const Window& w : windows_) n += w.end - w.begin;
    return n;
  }
  // Periodic: whole periods over [0, steps), then the rest, counted.
  const int64_t first = ((0 - phase_) % period_ + period_) % period_;  // position of step 0 in its period
  int64_t n = 0, k = 0;
  for (; k < steps_ && (k + first) % period_ != 0; ++k) n += active(k) ? 1 : 0;  // up to a period start
  const int64_t whole = (steps_ - k) / period_;
  n += whole * on_;
  for (k += whole * period_; k < steps_; ++k) n += active(k) ? 1 : 0;
  return n;
}

}  // namespace sbw
