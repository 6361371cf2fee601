#include "launch/domain_lock.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "runtime/config.h"

namespace sbw {

DomainLock::DomainLock(int64_t domain_id, const std::string& host, const std::string& out_dir) {
  const std::string path =
      fmt::format("/tmp/sbw-dds-domain-{}{}.lock", domain_id, host.empty() ? std::string() : "-host-" + host);
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd_ < 0) return;  // cannot check (read-only /tmp): go on unchecked
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    char holder[512] = {};
    const ssize_t n = ::pread(fd_, holder, sizeof holder - 1, 0);
    std::string who = n > 0 ? std::string(holder, static_cast<std::size_t>(n)) : "another launch";
    while (!who.empty() && who.back() == '\n') who.pop_back();
    ::close(fd_);
    fd_ = -1;
    throw ConfigError(fmt::format(
        "DDS domain {} is in use on this host by {} ({}); two runs on one domain break each other: give this "
        "one another --domain-id",
        domain_id, who, path));
  }
  const std::string me = fmt::format("sbw launch pid {} into {}\n", getpid(), out_dir);
  if (::ftruncate(fd_, 0) == 0) (void)!::pwrite(fd_, me.data(), me.size(), 0);
}

DomainLock::~DomainLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

}  // namespace sbw
