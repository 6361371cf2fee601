#include "launch/live_status.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "runtime/text_file.h"
#include "runtime/transport.h"  // steady_seconds

namespace sbw {
namespace {

constexpr std::chrono::seconds kWritePeriod{1};

void write_status_file(const std::string& path, const ProcessStatus& s) {
  nlohmann::json j = {{"step", s.step},
                      {"steps", s.steps},
                      {"deadline_misses", s.deadline_misses},
                      {"worst_input_age_us", s.worst_input_age_us},
                      {"worst_component", s.worst_component}};
  // Replaced whole (rename), never fsync'd: a status, not a result.
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << j.dump() << "\n";
    if (!out) return;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
}

}  // namespace

LiveStatusWriter::LiveStatusWriter(std::string path, const std::map<std::string, ComponentTiming>& timing)
    : path_(std::move(path)), timing_(timing), next_(std::chrono::steady_clock::now() + kWritePeriod) {
  thread_ = std::thread([this] { write_loop(); });
}

LiveStatusWriter::~LiveStatusWriter() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void LiveStatusWriter::step_complete(int64_t step) {
  status_.step = step;
  const auto now = std::chrono::steady_clock::now();
  if (now < next_) return;
  next_ = now + kWritePeriod;
  publish();
}

void LiveStatusWriter::publish() {
  int64_t misses = 0;
  for (const auto& [name, t] : timing_) {
    misses += t.deadline_misses;
    std::size_t& seen = ages_seen_[name];
    for (std::size_t i = seen; i < t.input_age_us.size(); ++i)
      if (t.input_age_us[i] > status_.worst_input_age_us) {
        status_.worst_input_age_us = t.input_age_us[i];
        status_.worst_component = name;
      }
    seen = t.input_age_us.size();
  }
  status_.deadline_misses = misses;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_ = status_;
    has_pending_ = true;
  }
  wake_.notify_one();
}

void LiveStatusWriter::write_loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return has_pending_ || stopping_; });
    if (has_pending_) {
      const ProcessStatus s = pending_;
      has_pending_ = false;
      lock.unlock();
      write_status_file(path_, s);
      lock.lock();
    }
    if (stopping_ && !has_pending_) return;
  }
}

bool read_process_status(const std::string& path, ProcessStatus& out) {
  const std::optional<std::string> text = read_text_file(path);
  if (!text) return false;
  const nlohmann::json j = nlohmann::json::parse(*text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return false;
  out.step = j.value("step", int64_t{-1});
  out.steps = j.value("steps", int64_t{0});
  out.deadline_misses = j.value("deadline_misses", int64_t{0});
  out.worst_input_age_us = j.value("worst_input_age_us", 0.0);
  out.worst_component = j.value("worst_component", std::string());
  return true;
}

LiveStatusPrinter::LiveStatusPrinter(std::string processes_dir, std::vector<std::string> processes, double period_s)
    : dir_(std::move(processes_dir)),
      processes_(std::move(processes)),
      period_(steady_seconds(period_s)),
      terminal_(::isatty(STDERR_FILENO) == 1),
      next_(std::chrono::steady_clock::now() + period_),
      cpu_at_last_line_(read_host_cpu()) {}

std::vector<std::pair<std::string, ProcessStatus>> LiveStatusPrinter::read_statuses() const {
  std::vector<std::pair<std::string, ProcessStatus>> statuses;
  for (const std::string& p : processes_) {
    ProcessStatus s;
    if (read_process_status(dir_ + "/" + p + ".status", s)) statuses.emplace_back(p, s);
  }
  return statuses;
}

std::string LiveStatusPrinter::line() const {
  const auto statuses = read_statuses();
  if (statuses.empty()) return "";
  int64_t slowest = statuses.front().second.step, steps = 0, misses = 0;
  double worst = 0;
  std::string worst_component;
  std::vector<std::string> missing_by;
  for (const auto& [p, s] : statuses) {
    slowest = std::min(slowest, s.step);
    steps = std::max(steps, s.steps);
    misses += s.deadline_misses;
    if (s.deadline_misses > 0) missing_by.push_back(fmt::format("{} {}", p, s.deadline_misses));
    if (s.worst_input_age_us > worst) {
      worst = s.worst_input_age_us;
      worst_component = s.worst_component;
    }
  }
  return fmt::format("[live] step {}/{}: deadline misses {}{}, worst input age {:.0f} us{}", slowest + 1, steps, misses,
                     missing_by.empty() ? "" : fmt::format(" ({})", fmt::join(missing_by, ", ")), worst,
                     worst_component.empty() ? "" : " (" + worst_component + ")");
}

int64_t LiveStatusPrinter::deadline_misses() const {
  int64_t misses = 0;
  for (const auto& [p, s] : read_statuses()) misses += s.deadline_misses;
  return misses;
}

void LiveStatusPrinter::tick() {
  const auto now = std::chrono::steady_clock::now();
  if (now < next_) return;
  next_ = now + period_;
  ++ticks_;
  if (!terminal_ && ticks_ % 5 != 0) return;  // a log file gets a line every 5 periods
  std::string text = line();
  if (text.empty()) return;
  const std::optional<HostCpuTicks> cpu = read_host_cpu();
  if (const auto shares = host_cpu_between(cpu_at_last_line_, cpu))
    text += fmt::format(", host CPU stolen {:.1f} %", shares->steal_percent);
  cpu_at_last_line_ = cpu;
  if (terminal_) {
    std::fprintf(stderr, "\r%s\033[K", text.c_str());
    printed_in_place_ = true;
  } else {
    std::fprintf(stderr, "%s\n", text.c_str());
  }
  std::fflush(stderr);
}

void LiveStatusPrinter::finish() {
  // The final figures (each process's last status is its result's), also
  // where the ticker never got a CPU during the run.
  const std::string text = line();
  if (terminal_ && (printed_in_place_ || !text.empty()))
    std::fprintf(stderr, "\r%s\033[K\n", text.c_str());
  else if (!text.empty())
    std::fprintf(stderr, "%s\n", text.c_str());
  printed_in_place_ = false;
  std::fflush(stderr);
}

}  // namespace sbw
