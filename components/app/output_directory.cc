#include "app/output_directory.h"

#include <fmt/chrono.h>
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>

#include "app/run.h"
#include "runtime/atomic_file.h"

namespace sbw {

OutputDirectory::OutputDirectory(const std::string& dir, const std::string& what) : dir_(dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw FileWriteError(fmt::format("cannot create the output directory {}: {}", dir, ec.message()));
  for (const char* stale : {kSummaryFile, "recording.csv", "recording.mcap"}) fs::remove(fs::path(dir) / stale, ec);
  const auto now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  write_file_atomically((fs::path(dir) / kRunningMarker).string(),
                        fmt::format("{} (pid {}) started at {:%Y-%m-%d %H:%M:%S} UTC\n", what, getpid(),
                                    fmt::gmtime(now)));
}

void OutputDirectory::complete() {
  std::error_code ec;
  std::filesystem::remove(std::filesystem::path(dir_) / kRunningMarker, ec);
}

}  // namespace sbw
