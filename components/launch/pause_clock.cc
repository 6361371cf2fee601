#include "launch/pause_clock.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

namespace sbw {

static_assert(std::atomic<int64_t>::is_always_lock_free, "a shared mapping needs a lock-free atomic");

void PauseClock::create(const std::string& path) {
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int64_t zero = 0;
  const bool ok = fd >= 0 && write(fd, &zero, sizeof zero) == static_cast<ssize_t>(sizeof zero);
  const int error = errno;
  if (fd >= 0) close(fd);
  if (!ok)
    throw std::runtime_error(fmt::format("cannot write the run's pause clock {}: {}", path, std::strerror(error)));
}

PauseClock::PauseClock(const std::string& path) {
  const int fd = open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0)
    throw std::runtime_error(fmt::format("cannot open the run's pause clock {}: {}", path, std::strerror(errno)));
  void* p = mmap(nullptr, sizeof(int64_t), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  const int error = errno;
  close(fd);
  if (p == MAP_FAILED)
    throw std::runtime_error(fmt::format("cannot map the run's pause clock {}: {}", path, std::strerror(error)));
  shift_ = static_cast<std::atomic<int64_t>*>(p);
}

PauseClock::~PauseClock() {
  if (shift_ != nullptr) munmap(static_cast<void*>(shift_), sizeof(int64_t));
}

}  // namespace sbw
