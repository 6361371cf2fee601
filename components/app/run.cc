#include "app/run.h"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app/consistency.h"
#include "recorder/recorder.h"
#include "runtime/local_transport.h"

namespace sbw {
namespace {

void write_text_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace

std::vector<ScheduledComponent> build_components(const Deployment& d, const ComponentRegistry& registry,
                                                 const std::string& out_dir) {
  check_consistency(d);
  std::vector<ScheduledComponent> out;
  for (const ComponentSpec& spec : d.components) {
    const ComponentType* type = registry.find(spec.type);
    BuildContext ctx{component_seed(d, spec.name), d.period_ns, spec.every, d.steps, out_dir};
    std::unique_ptr<Component> c = type->create(spec.name, *spec.params, ctx);
    for (const auto& [port, topic] : spec.remap) {
      bool found = false;
      for (InputPortBase* in : c->inputs())
        if (in->name() == port) in->set_topic(topic), found = true;
      for (OutputPortBase* o : c->outputs())
        if (o->name() == port) o->set_topic(topic), found = true;
      if (!found) {
        std::vector<std::string> ports;
        for (InputPortBase* in : c->inputs()) ports.push_back(in->name());
        for (OutputPortBase* o : c->outputs()) ports.push_back(o->name());
        ConfigLocation at = spec.where;
        at.path += ".remap." + port;
        throw_config_error(at, fmt::format("component type '{}' has no port '{}' (ports: {})", spec.type, port,
                                           fmt::join(ports, ", ")));
      }
    }
    out.push_back(ScheduledComponent{std::move(c), spec.every});
  }
  return out;
}

std::chrono::steady_clock::time_point realtime_start_soon() {
  return std::chrono::steady_clock::now() + std::chrono::milliseconds(50);
}

std::vector<std::string> check_wiring(const Deployment& d, const ComponentRegistry& registry) {
  LocalTransport transport;
  Executor executor(build_components(d, registry, ""), transport, RunIdentity{d.run_id, d.hash, d.period_ns});
  return executor.order();
}

RunReport run_deployment(const Deployment& d, const ComponentRegistry& registry, const RunOptions& options) {
  if (!options.out_dir.empty()) {
    std::filesystem::create_directories(options.out_dir);
    // Written first, so a failed run can still be repeated exactly.
    write_text_file(options.out_dir + "/" + kResolvedDeploymentFile, d.resolved_yaml);
  }
  LocalTransport transport;
  Executor executor(build_components(d, registry, options.out_dir), transport,
                    RunIdentity{d.run_id, d.hash, d.period_ns});
  RunReport report;
  report.order = executor.order();
  std::function<void(int64_t)> progress;
  if (options.progress) progress = [&](int64_t k) { options.progress(k, d.steps); };
  const int64_t progress_every = std::max<int64_t>(1, d.steps / 10);

  const auto start = std::chrono::steady_clock::now();
  if (d.mode == "realtime") {
    RealtimeOptions rt;
    rt.start = realtime_start_soon();
    for (const ComponentSpec& c : d.components) rt.policies[c.name] = c.realtime;
    std::map<std::string, ComponentTiming> timing;
    report.outcome = executor.run_realtime(d.steps, rt, timing, progress, progress_every);
    report.realtime = true;
    for (auto& [name, t] : timing) report.timing[name] = summarize(t);
  } else {
    report.outcome = executor.run(d.steps, progress, progress_every);
  }
  report.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report.simulated_seconds = static_cast<double>(report.outcome.steps_completed * d.period_ns) * 1e-9;
  report.real_time_factor = report.wall_seconds > 0 ? report.simulated_seconds / report.wall_seconds : 0.0;

  for (const std::string& name : report.order) {
    if (auto* rec = dynamic_cast<RecorderComponent*>(executor.find(name))) {
      report.stats = rec->statistics();
      report.has_stats = true;
      if (!rec->write_error().empty() && report.outcome.code != RunOutcome::Code::kFailed)
        report.outcome = {RunOutcome::Code::kFailed, report.outcome.steps_completed, name,
                          "recording " + rec->path() + ": " + rec->write_error()};
      break;
    }
  }
  if (!options.out_dir.empty()) write_text_file(options.out_dir + "/" + kSummaryFile, summary_json(d, report));
  return report;
}

std::string summary_json(const Deployment& d, const RunReport& r) {
  nlohmann::ordered_json j;
  j["deployment"] = d.name;
  j["deployment_file"] = d.file;
  j["deployment_hash"] = fmt::format("{:016x}", d.hash);
  j["seed"] = d.seed;
  j["outcome"] = outcome_code_name(r.outcome.code);
  j["diverged"] = r.outcome.code == RunOutcome::Code::kDiverged;
  j["stopped_by"] = r.outcome.component;
  j["message"] = r.outcome.message;
  j["steps_planned"] = d.steps;
  j["steps_completed"] = r.outcome.steps_completed;
  j["simulated_seconds"] = r.simulated_seconds;
  if (r.has_stats) {
    const RunStatistics& s = r.stats;
    j["rows_recorded"] = s.rows;
    j["max_funnel_ratio"] = s.max_funnel_ratio;
    j["funnel_violations"] = {{"count", s.funnel_violations},
                              {"first_time", s.funnel_violations > 0 ? nlohmann::json(s.first_violation_time)
                                                                     : nlohmann::json(nullptr)}};
    j["tracking_error"] = {{"rms", s.rms_error},
                           {"max_abs", s.max_abs_error},
                           {"rms_after_settle", s.rms_error_after},
                           {"max_abs_after_settle", s.max_abs_error_after}};
    j["peak_abs_u_m"] = s.peak_abs_u_m;
    j["time_outside_funnel_s"] = s.time_outside_funnel;
    j["control_energy"] = s.control_energy;
    j["chattering_total_variation_u_m"] = s.chattering;
  }
  if (r.has_stats && r.stats.latency.count > 0)
    j["end_to_end_latency_us"] = {{"p50", r.stats.latency.p50},
                                  {"p99", r.stats.latency.p99},
                                  {"max", r.stats.latency.max},
                                  {"count", r.stats.latency.count}};
  j["mode"] = d.mode;
  if (r.realtime || !r.timing.empty()) {
    nlohmann::ordered_json rt;
    for (const auto& [name, t] : r.timing)
      rt[name] = {{"steps", t.steps},
                  {"deadline_misses", t.deadline_misses},
                  {"overruns", t.overruns},
                  {"stale_input_steps", t.stale_steps},
                  {"compute_us", {{"p50", t.compute_us.p50}, {"p99", t.compute_us.p99}, {"max", t.compute_us.max}}},
                  {"input_age_us",
                   {{"p50", t.input_age_us.p50}, {"p99", t.input_age_us.p99}, {"max", t.input_age_us.max}}}};
    j["realtime"] = rt;
  }
  j["wall_seconds"] = r.wall_seconds;
  j["real_time_factor"] = r.real_time_factor;
  j["execution_order"] = r.order;
  return j.dump(2) + "\n";
}

std::string summary_text(const Deployment& d, const RunReport& r) {
  std::string s = fmt::format("{}: {} after {} of {} steps ({:.3f} s simulated) in {:.1f} ms wall, {:.0f}x real time\n",
                              d.name, outcome_code_name(r.outcome.code), r.outcome.steps_completed, d.steps,
                              r.simulated_seconds, r.wall_seconds * 1e3, r.real_time_factor);
  if (!r.outcome.completed()) s += fmt::format("  stopped by '{}': {}\n", r.outcome.component, r.outcome.message);
  if (r.has_stats) {
    const RunStatistics& st = r.stats;
    s += fmt::format("  funnel: max |chi_1|/mu = {:.4f}, violations = {}", st.max_funnel_ratio, st.funnel_violations);
    if (st.funnel_violations > 0) s += fmt::format(" (first at t = {:.4f} s)", st.first_violation_time);
    s += "\n";
    s += fmt::format("  tracking error: rms {:.3e} rad, max {:.3e} rad; after settling: rms {:.3e}, max {:.3e}\n",
                     st.rms_error, st.max_abs_error, st.rms_error_after, st.max_abs_error_after);
    s += fmt::format("  peak |u_m| = {:.4g} N m\n", st.peak_abs_u_m);
    if (st.latency.count > 0)
      s += fmt::format("  end-to-end latency sensor -> torque: p50 {:.0f} us, p99 {:.0f} us, max {:.0f} us ({} steps)\n",
                       st.latency.p50, st.latency.p99, st.latency.max, st.latency.count);
  }
  for (const auto& [name, t] : r.timing)
    s += fmt::format("  {:15} misses {:5} overruns {:4} stale {:5}  compute p50/p99/max {:.0f}/{:.0f}/{:.0f} us  "
                     "input age p50/p99/max {:.0f}/{:.0f}/{:.0f} us\n",
                     name, t.deadline_misses, t.overruns, t.stale_steps, t.compute_us.p50, t.compute_us.p99,
                     t.compute_us.max, t.input_age_us.p50, t.input_age_us.p99, t.input_age_us.max);
  return s;
}

}  // namespace sbw
