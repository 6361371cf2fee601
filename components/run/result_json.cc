#include "run/result_json.h"

#include <cmath>

namespace sbw {
namespace {

// JSON has no NaN: nlohmann writes null, which reads back as NaN.
double number(const Json& j) { return j.is_number() ? j.get<double>() : std::nan(""); }

Json percentiles_json(const Percentiles& p) { return {{"p50", p.p50}, {"p99", p.p99}, {"max", p.max}}; }
Percentiles percentiles_from(const Json& j, int64_t count) {
  return {number(j.at("p50")), number(j.at("p99")), number(j.at("max")), count};
}

}  // namespace

void write_outcome(Json& j, const RunOutcome& o) {
  j["outcome"] = outcome_code_name(o.code);
  j["diverged"] = o.code == RunOutcome::Code::kDiverged;
  j["stopped_by"] = o.component;
  j["message"] = o.message;
  if (!o.completed()) {
    Json f = {{"kind", failure_kind_name(o.kind)}, {"step", o.step}};
    if (!o.peer.empty()) f["peer"] = o.peer;
    if (o.detected_unix_ns > 0) f["detected_unix_ns"] = o.detected_unix_ns;
    j["failure"] = f;
  }
}

RunOutcome read_outcome(const Json& j) {
  RunOutcome o;
  o.code = outcome_code_of(j.value("outcome", "failed"));
  o.component = j.value("stopped_by", "");
  o.message = j.value("message", "");
  o.steps_completed = j.value("steps_completed", int64_t{0});
  if (j.contains("failure")) {
    const Json& f = j.at("failure");
    o.kind = failure_kind_of(f.value("kind", "none"));
    o.step = f.value("step", int64_t{-1});
    o.peer = f.value("peer", "");
    o.detected_unix_ns = f.value("detected_unix_ns", int64_t{0});
  }
  return o;
}

void write_metrics(Json& j, const RunMetrics& m) {
  j["max_funnel_ratio"] = m.max_funnel_ratio;
  j["funnel_violations"] = {{"count", m.funnel_violations},
                            {"first_time", m.funnel_violations > 0 ? Json(m.first_violation_time) : Json(nullptr)}};
  j["tracking_error"] = {{"rms", m.rms_error},
                         {"max_abs", m.max_abs_error},
                         {"rms_after_settle", m.rms_error_after},
                         {"max_abs_after_settle", m.max_abs_error_after},
                         {"settle_time", m.settle_time}};
  j["peak_abs_u_m"] = m.peak_abs_u_m;
  j["time_outside_funnel_s"] = m.time_outside_funnel;
  j["control_energy"] = m.control_energy;
  j["chattering_total_variation_u_m"] = m.chattering;
  j["iae"] = m.iae;
  j["observer_error_rms"] = m.observer_error_rms;
  j["golden_deviation"] = m.golden_deviation;
  j["metric_steps"] = m.steps;
  j["metric_last_time"] = m.last_time;
  if (!m.windows.empty()) {
    Json w = Json::array();
    for (const FaultWindowMetrics& x : m.windows)
      w.push_back({{"fault", x.fault},
                   {"index", x.index},
                   {"start", x.start},
                   {"end", x.end},
                   {"rms_error", x.rms_error},
                   {"max_abs_error", x.max_abs_error},
                   {"iae", x.iae},
                   {"max_funnel_ratio", x.max_funnel_ratio},
                   {"violations", x.violations},
                   {"recovery_time", x.recovery_time}});
    j["fault_windows"] = {{"recovery_band", m.recovery_band}, {"windows", w}};
  }
  if (m.latency_us.count > 0) {
    Json l = percentiles_json(m.latency_us);
    l["count"] = m.latency_us.count;
    j["end_to_end_latency_us"] = l;
  }
}

RunMetrics read_metrics(const Json& j) {
  RunMetrics m;
  m.max_funnel_ratio = number(j.at("max_funnel_ratio"));
  m.funnel_violations = j.at("funnel_violations").at("count").get<int64_t>();
  const Json& first = j.at("funnel_violations").at("first_time");
  m.first_violation_time = first.is_number() ? first.get<double>() : -1.0;
  const Json& e = j.at("tracking_error");
  m.rms_error = number(e.at("rms"));
  m.max_abs_error = number(e.at("max_abs"));
  m.rms_error_after = number(e.at("rms_after_settle"));
  m.max_abs_error_after = number(e.at("max_abs_after_settle"));
  m.settle_time = number(e.at("settle_time"));
  m.peak_abs_u_m = number(j.at("peak_abs_u_m"));
  m.time_outside_funnel = number(j.at("time_outside_funnel_s"));
  m.control_energy = number(j.at("control_energy"));
  m.chattering = number(j.at("chattering_total_variation_u_m"));
  m.iae = number(j.value("iae", Json(0.0)));
  m.observer_error_rms = number(j.value("observer_error_rms", Json(-1.0)));
  m.golden_deviation = number(j.value("golden_deviation", Json(-1.0)));
  m.steps = j.at("metric_steps").get<int64_t>();
  m.last_time = number(j.at("metric_last_time"));
  if (j.contains("fault_windows")) {
    const Json& fw = j.at("fault_windows");
    m.recovery_band = number(fw.at("recovery_band"));
    for (const Json& x : fw.at("windows"))
      m.windows.push_back({x.at("fault").get<std::string>(), x.at("index").get<int64_t>(), number(x.at("start")),
                           number(x.at("end")), number(x.at("rms_error")), number(x.at("max_abs_error")),
                           number(x.at("iae")), number(x.at("max_funnel_ratio")), x.at("violations").get<int64_t>(),
                           number(x.at("recovery_time"))});
  }
  if (j.contains("end_to_end_latency_us")) {
    const Json& l = j.at("end_to_end_latency_us");
    m.latency_us = percentiles_from(l, l.at("count").get<int64_t>());
  }
  return m;
}

Json timing_json(const TimingSummary& t) {
  return {{"steps", t.steps},
          {"deadline_misses", t.deadline_misses},
          {"overruns", t.overruns},
          {"stale_input_steps", t.stale_steps},
          {"skipped_steps", t.skipped_steps},
          {"stale_skipped_steps", t.stale_skipped_steps},
          {"fault_delayed_steps", t.injected_steps},
          {"delayed_inputs_waited", t.delayed_inputs_waited},
          {"pauses", t.pauses},
          {"paused_ms", static_cast<double>(t.paused_ns) * 1e-6},
          {"first_stale_input", t.first_stale_input},
          {"compute_us", percentiles_json(t.compute_us)},
          {"input_age_us", percentiles_json(t.input_age_us)}};
}

TimingSummary timing_from(const Json& j) {
  TimingSummary t;
  t.steps = j.at("steps").get<int64_t>();
  t.deadline_misses = j.at("deadline_misses").get<int64_t>();
  t.overruns = j.at("overruns").get<int64_t>();
  t.stale_steps = j.at("stale_input_steps").get<int64_t>();
  t.skipped_steps = j.value("skipped_steps", int64_t{0});
  t.stale_skipped_steps = j.value("stale_skipped_steps", int64_t{0});
  t.injected_steps = j.value("fault_delayed_steps", int64_t{0});
  t.delayed_inputs_waited = j.value("delayed_inputs_waited", int64_t{0});
  t.pauses = j.value("pauses", int64_t{0});
  t.paused_ns = std::llround(j.value("paused_ms", 0.0) * 1e6);
  t.first_stale_input = j.value("first_stale_input", "");
  t.compute_us = percentiles_from(j.at("compute_us"), t.steps);
  t.input_age_us = percentiles_from(j.at("input_age_us"), t.steps);
  return t;
}

Json recording_json(const RecordingResult& r) { return {{"path", r.path}, {"format", r.format}, {"rows", r.rows}}; }

RecordingResult recording_from(const Json& j) {
  RecordingResult r;
  r.path = j.value("path", "");
  r.format = j.value("format", "csv");
  r.rows = j.value("rows", int64_t{0});
  return r;
}

Json results_json(const RunResults& r) {
  Json j = Json::object();
  if (r.metrics) {
    Json m;
    write_metrics(m, *r.metrics);
    j["metrics"] = m;
  }
  if (r.recording) j["recording"] = recording_json(*r.recording);
  if (!r.faults.empty()) j["faults"] = faults_json(r.faults);
  return j;
}

Json faults_json(const std::map<std::string, FaultReport>& faults) {
  Json j = Json::object();
  for (const auto& [name, f] : faults)
    j[name] = {{"kind", f.kind},
               {"target", f.target},
               {"active_steps", f.active_steps},
               {"delivery_events", f.delivery_events}};
  return j;
}

std::map<std::string, FaultReport> faults_from(const Json& j) {
  std::map<std::string, FaultReport> out;
  for (const auto& [name, f] : j.items())
    out[name] = {f.value("kind", ""), f.value("target", ""), f.value("active_steps", int64_t{0}),
                 f.value("delivery_events", int64_t{0})};
  return out;
}

RunResults results_from(const Json& j) {
  RunResults r;
  if (j.contains("metrics")) r.metrics = read_metrics(j.at("metrics"));
  if (j.contains("recording")) r.recording = recording_from(j.at("recording"));
  if (j.contains("faults")) r.faults = faults_from(j.at("faults"));
  return r;
}

}  // namespace sbw
