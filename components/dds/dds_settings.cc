#include "dds/dds_settings.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>

namespace sbw {

Check<std::vector<std::string>> DdsSettings::ipv4_ports() {
  return [](const std::vector<std::string>& peers) {
    for (const std::string& p : peers) {
      int a[4], port;
      char tail;
      if (std::sscanf(p.c_str(), "%d.%d.%d.%d:%d%c", &a[0], &a[1], &a[2], &a[3], &port, &tail) != 5 ||
          std::any_of(a, a + 4, [](int x) { return x < 0 || x > 255; }) || port < 1 || port > 65535)
        return fmt::format("must be IPv4:PORT entries (e.g. 127.0.0.1:7650), got '{}'", p);
    }
    return std::string();
  };
}

const std::string& DdsSettings::implementation_of(const std::string& process) const {
  static const std::string kFast = "fastdds", kCyclone = "cyclonedds";
  if (std::find(cyclonedds_processes.begin(), cyclonedds_processes.end(), process) != cyclonedds_processes.end())
    return kCyclone;
  if (std::find(fastdds_processes.begin(), fastdds_processes.end(), process) != fastdds_processes.end()) return kFast;
  return implementation;
}

Check<int64_t> DdsSettings::in_domain_range() {
  return [](const int64_t& id) {
    return (id >= 0 && id <= 232) ? std::string() : fmt::format("must be in [0, 232], got {}", id);
  };
}

}  // namespace sbw
