#include "host/host_measurement.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>

#include "host/host_damon.h"

namespace sbw {

HostMeasurement::HostMeasurement(HostMeasurementOptions options) : options_(std::move(options)) {
  if (!options_.realtime) return;
  figures_.damon_running = running_kdamonds();
  if (!figures_.damon_running->empty()) spdlog::warn("[launch] {}", damon_warning(*figures_.damon_running));
  if (options_.wakeup_probe) {
    probe_.emplace(true, allowed_cpus());
    if (!probe_->fifo())
      spdlog::warn(
          "[launch] --wakeup-probe runs at SCHED_OTHER (SCHED_FIFO needs root): the loop's own load "
          "is in its figures");
  }
}

HostMeasurement::~HostMeasurement() = default;

void HostMeasurement::start() {
  first_ = last_ = take_host_snapshot(probe_ ? &*probe_ : nullptr);  // the probe counts from here
  next_row_ = first_.at + std::chrono::seconds(1);
  if (options_.realtime) timeline_.emplace(options_.timeline_path, probe_.has_value(), first_);
}

void HostMeasurement::row(const std::function<int64_t()>& misses_so_far) {
  HostSnapshot now = take_host_snapshot(probe_ ? &*probe_ : nullptr);
  const KernelThreadsCpu kernel = kernel_threads_between(last_.kernel_threads, now.kernel_threads);
  for (const auto& [name, seconds] : kernel.by_name) kernel_seconds_by_name_[name] += seconds;
  probe_sum_.wakeups += now.probe_since_last.wakeups;
  probe_sum_.late += now.probe_since_last.late;
  probe_sum_.max_late_ns = std::max(probe_sum_.max_late_ns, now.probe_since_last.max_late_ns);
  if (timeline_) timeline_->write_row(last_, now, misses_so_far(), kernel.seconds);
  last_ = std::move(now);
}

void HostMeasurement::tick(const std::function<int64_t()>& misses_so_far) {
  const auto now = std::chrono::steady_clock::now();
  if (!timeline_ || now < next_row_) return;
  row(misses_so_far);
  next_row_ = last_.at + std::chrono::seconds(1);  // rows at least a second apart, and no catch-up rows after a hold-up
}

const HostFigures& HostMeasurement::finish(const std::function<int64_t()>& misses_so_far) {
  // Stopped first: each of its threads has then counted every period due
  // before the stop, and the last reading holds them.
  if (probe_) probe_->stop();
  row(misses_so_far);
  figures_.seconds = std::chrono::duration<double>(last_.at - first_.at).count();
  figures_.cpu = host_cpu_between(first_.cpu, last_.cpu);
  if (!first_.kernel_threads.empty()) {
    KernelThreadsCpu kernel;
    for (const auto& [name, seconds] : kernel_seconds_by_name_) {
      kernel.seconds += seconds;
      kernel.by_name.emplace_back(name, seconds);
    }
    std::stable_sort(kernel.by_name.begin(), kernel.by_name.end(),
                     [](const auto& a, const auto& b) { return a.second > b.second; });
    figures_.kernel_threads = std::move(kernel);
  }
  if (probe_) {
    figures_.wakeups = probe_sum_;
    figures_.wakeups_fifo = probe_->fifo();
    figures_.wakeup_span = probe_->between(first_.at_ns, last_.at_ns);
    write_late_wakeups(options_.late_wakeups_path, figures_.wakeup_span->late);
    probe_.reset();
  }
  timeline_.reset();
  return figures_;
}

void HostMeasurement::add_to_summary(nlohmann::ordered_json& summary) const {
  const HostFigures& f = figures_;
  if (f.cpu)
    summary["host_cpu"] = {{"cpus", f.cpu->cpus},
                           {"busy_percent", f.cpu->busy_percent},
                           {"idle_percent", f.cpu->idle_percent},
                           {"steal_percent", f.cpu->steal_percent}};
  if (f.wakeups) {
    nlohmann::ordered_json& w = summary["wakeup_probe"];
    w = {{"policy", wakeup_probe_policy(f.wakeups_fifo)},
         {"wakeups", f.wakeups->wakeups},
         {"later_than_500us", f.wakeups->late},
         {"max_late_us", 1e-3 * static_cast<double>(f.wakeups->max_late_ns)}};
    if (f.wakeup_span) {
      nlohmann::ordered_json per_cpu = nlohmann::ordered_json::array();
      for (const WakeupSpan::Cpu& c : f.wakeup_span->per_cpu)
        per_cpu.push_back(
            {{"cpu", c.cpu}, {"later_than_500us", c.late}, {"max_late_us", 1e-3 * static_cast<double>(c.max_late_ns)}});
      w["per_cpu"] = per_cpu;
      w["periods"] = f.wakeup_span->periods;
      w["periods_with_a_late_wakeup"] = f.wakeup_span->periods_with_a_late_wakeup;
      w["late_wakeups_file"] = std::filesystem::path(options_.late_wakeups_path).filename().string();
    }
  }
  if (f.damon_running) summary["host_damon"] = {{"kdamonds_on", *f.damon_running}};
  if (f.kernel_threads) {
    nlohmann::ordered_json top = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < std::min<std::size_t>(5, f.kernel_threads->by_name.size()); ++i)
      top.push_back({{"name", f.kernel_threads->by_name[i].first}, {"seconds", f.kernel_threads->by_name[i].second}});
    summary["kernel_threads"] = {{"seconds", f.kernel_threads->seconds}, {"over_seconds", f.seconds}, {"top", top}};
  }
}

std::string host_figures_text(const HostFigures& f, int64_t deadline_misses) {
  std::string text;
  if (f.damon_running && deadline_misses > 0) {
    if (f.cpu)
      text += fmt::format(
          "  this host's {} CPUs during the run: busy {:.1f} %, idle {:.1f} %, stolen by the "
          "hypervisor {:.1f} %\n",
          f.cpu->cpus, f.cpu->busy_percent, f.cpu->idle_percent, f.cpu->steal_percent);
    if (f.kernel_threads) text += fmt::format("  {}\n", kernel_threads_line(*f.kernel_threads, f.seconds));
    text += "  (what the host did while the loop missed deadlines: docs/distributed.md, \"Deadline misses\")\n";
  }
  if (f.wakeups) {
    const WakeupCounts& w = *f.wakeups;
    text += fmt::format(
        "  the machine's own wake-ups (--wakeup-probe, 1 kHz, {}): {} of {} later than 500 us "
        "({:.3f} %), latest {:.0f} us\n",
        wakeup_probe_policy(f.wakeups_fifo), w.late, w.wakeups,
        100.0 * static_cast<double>(w.late) / static_cast<double>(std::max<int64_t>(1, w.wakeups)),
        1e-3 * static_cast<double>(w.max_late_ns));
    if (f.wakeup_span && f.wakeup_span->per_cpu.size() > 1)
      text += fmt::format(
          "  periods in which one of its {} CPUs' threads woke late (a loop on every CPU is held by "
          "any): {} of {} ({:.3f} %)\n",
          f.wakeup_span->per_cpu.size(), f.wakeup_span->periods_with_a_late_wakeup, f.wakeup_span->periods,
          100.0 * static_cast<double>(f.wakeup_span->periods_with_a_late_wakeup) /
              static_cast<double>(std::max<int64_t>(1, f.wakeup_span->periods)));
  }
  return text;
}

}  // namespace sbw
