#include "run/output_directory.h"

#include <fmt/chrono.h>
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>

#include "runtime/atomic_file.h"

namespace sbw {
namespace {

// A summary is some 10 kB (a launch of seven processes); a larger one is written the ordinary way.
constexpr std::size_t kSummaryReserveBytes = 256 * 1024;

}  // namespace

OutputDirectory::OutputDirectory(const std::string& dir, const std::string& what) : dir_(dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw FileWriteError(fmt::format("cannot create the output directory {}: {}", dir, ec.message()));
  for (const std::string& stale : {std::string(kSummaryFile), ReservedFile::reserve_of(kSummaryFile),
                                   std::string("recording.csv"), std::string("recording.mcap")})
    fs::remove(fs::path(dir) / stale, ec);
  const auto now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  write_file_atomically(
      (fs::path(dir) / kRunningMarker).string(),
      fmt::format("{} (pid {}) started at {:%Y-%m-%d %H:%M:%S} UTC\n", what, getpid(), fmt::gmtime(now)));
  summary_ = std::make_unique<ReservedFile>((fs::path(dir) / kSummaryFile).string(), kSummaryReserveBytes);
}

void OutputDirectory::write_summary(const std::string& json) {
  summary_->write(json);
  std::error_code ec;
  std::filesystem::remove(std::filesystem::path(dir_) / kRunningMarker, ec);
}

}  // namespace sbw
