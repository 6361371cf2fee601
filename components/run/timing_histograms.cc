#include "run/timing_histograms.h"

#include <cmath>
#include <sstream>
#include <vector>

#include "runtime/atomic_file.h"

namespace sbw {
namespace {

void add_histogram(std::ostringstream& out, const std::string& component, const char* quantity,
                   const std::vector<float>& values_us) {
  std::map<long long, long long> bins;
  for (float v : values_us)
    if (std::isfinite(v)) ++bins[static_cast<long long>(std::floor(std::max(0.0f, v)))];
  for (const auto& [us, count] : bins) out << component << ',' << quantity << ',' << us << ',' << count << '\n';
}

}  // namespace

void write_timing_histograms(const std::string& path, const std::map<std::string, ComponentTiming>& timing) {
  std::ostringstream out;
  out << "component,quantity,us,count\n";
  for (const auto& [name, t] : timing) {
    add_histogram(out, name, "compute", t.compute_us);
    add_histogram(out, name, "input_age", t.input_age_us);
  }
  write_file_atomically(path, out.str());
}

}  // namespace sbw
