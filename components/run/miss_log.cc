#include "run/miss_log.h"

#include <sstream>
#include <vector>

#include "runtime/atomic_file.h"
#include "runtime/transport.h"  // steady_ns

namespace sbw {
namespace {

// How much later than start + k T step k was released (its pauses).
int64_t shift_at(const ComponentTiming& t, int64_t k) {
  int64_t shift = 0;
  for (const auto& [from, total] : t.release_shifts)
    if (from <= k) shift = total;
  return shift;
}

// One line per run of consecutive steps released a period apart (a run is cut where the releases moved).
void add_runs(std::ostringstream& out, const std::string& component, const char* kind, const ComponentTiming& t,
              const std::vector<int64_t>& steps, int64_t start_ns, int64_t period_ns) {
  for (std::size_t i = 0; i < steps.size();) {
    std::size_t j = i + 1;
    while (j < steps.size() && steps[j] == steps[j - 1] + 1 && shift_at(t, steps[j]) == shift_at(t, steps[i])) ++j;
    out << component << ',' << kind << ',' << steps[i] << ',' << (j - i) << ','
        << start_ns + steps[i] * period_ns + shift_at(t, steps[i]) << '\n';
    i = j;
  }
}

}  // namespace

void write_miss_log(const std::string& path, const std::map<std::string, ComponentTiming>& timing,
                    std::chrono::steady_clock::time_point start, int64_t period_ns) {
  const int64_t start_ns = steady_ns(start);
  std::ostringstream out;
  out << "component,kind,first_step,steps,first_release_ns\n";
  for (const auto& [name, t] : timing) {
    out << name << ",steps,0," << t.steps << ',' << start_ns << '\n';  // what it ran: the span misses are out of
    add_runs(out, name, "deadline_miss", t, t.missed_steps, start_ns, period_ns);
    add_runs(out, name, "overrun", t, t.overrun_steps, start_ns, period_ns);
    int64_t before = 0;
    for (const auto& [from, total] : t.release_shifts) {  // from step `from` on, `steps` periods later
      out << name << ",release_shift," << from << ',' << (total - before) / period_ns << ','
          << start_ns + from * period_ns + total << '\n';
      before = total;
    }
  }
  write_file_atomically(path, out.str());
}

}  // namespace sbw
