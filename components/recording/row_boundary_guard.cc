#include "recording/row_boundary_guard.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace sbw {
namespace {
constexpr char kComplete = 'k';
constexpr char kCommitted = 'c';  // followed by the committed length (8 bytes)

// The guard's whole life: wait for the writer, then leave the file whole.
[[noreturn]] void guard_main(int fd, int pipe_read) {
  // A Ctrl-C or SIGTERM to the process group must not kill the guard before
  // the writer is gone; it leaves by itself once the socket closes.
  signal(SIGINT, SIG_IGN);
  signal(SIGTERM, SIG_IGN);
  signal(SIGHUP, SIG_IGN);
  signal(SIGPIPE, SIG_IGN);
  // Every other descriptor closed, in three ranges around the two kept
  // (close_range: one system call, not one per possible descriptor).
  const unsigned low = static_cast<unsigned>(std::min(fd, pipe_read));
  const unsigned high = static_cast<unsigned>(std::max(fd, pipe_read));
  if (low > 3) ::close_range(3, low - 1, 0);
  if (high > low + 1) ::close_range(low + 1, high - 1, 0);
  ::close_range(high + 1, ~0U, 0);
  // Messages (a sequenced-packet socket keeps them whole): 'k' the file is
  // complete; 'c' + length: the file is whole up to there. End of file or an
  // error: the writer is gone.
  bool committed_known = false;
  uint64_t committed = 0;
  for (;;) {
    char message[9];
    const ssize_t n = ::read(pipe_read, message, sizeof message);
    if (n < 0 && errno == EINTR) continue;
    if (n >= 1 && message[0] == kComplete) _exit(0);
    if (n == 9 && message[0] == kCommitted) {
      std::memcpy(&committed, message + 1, 8);
      committed_known = true;
      continue;
    }
    break;
  }
  if (committed_known) {
    struct stat st;
    if (::fstat(fd, &st) == 0 && static_cast<uint64_t>(st.st_size) > committed)
      ::ftruncate(fd, static_cast<off_t>(committed));
  } else {
    truncate_to_last_newline(fd);
  }
  _exit(0);
}
}  // namespace

bool truncate_to_last_newline(int fd) {
  struct stat st;
  if (::fstat(fd, &st) != 0) return false;
  static char block[65536];  // static: no allocation in a forked child
  off_t end = st.st_size;
  while (end > 0) {
    const off_t start = end > static_cast<off_t>(sizeof block) ? end - static_cast<off_t>(sizeof block) : 0;
    const ssize_t got = ::pread(fd, block, static_cast<size_t>(end - start), start);
    if (got != end - start) return false;
    for (ssize_t i = got - 1; i >= 0; --i)
      if (block[i] == '\n') return st.st_size == start + i + 1 || ::ftruncate(fd, start + i + 1) == 0;
    end = start;
  }
  return ::ftruncate(fd, 0) == 0;
}

RowBoundaryGuard::RowBoundaryGuard(int fd) {
  // A socket pair rather than a pipe: send() with MSG_NOSIGNAL cannot raise
  // SIGPIPE in the writer if the guard was killed first.
  int fds[2];
  if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, fds) != 0)
    throw std::runtime_error(std::string("cannot start the recording's guard (socketpair): ") + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    throw std::runtime_error(std::string("cannot start the recording's guard (fork): ") + std::strerror(e));
  }
  if (pid == 0) guard_main(fd, fds[0]);
  ::close(fds[0]);
  guard_pid_ = pid;
  pipe_write_ = fds[1];
}

RowBoundaryGuard::~RowBoundaryGuard() { release(); }

void RowBoundaryGuard::commit(uint64_t length) {
  if (guard_pid_ < 0) return;
  char message[9];
  message[0] = kCommitted;
  std::memcpy(message + 1, &length, 8);
  while (::send(pipe_write_, message, sizeof message, MSG_NOSIGNAL) < 0 && errno == EINTR) {
  }
}

void RowBoundaryGuard::release() {
  if (guard_pid_ < 0) return;
  const char word = kComplete;
  while (::send(pipe_write_, &word, 1, MSG_NOSIGNAL) < 0 && errno == EINTR) {
  }
  ::close(pipe_write_);
  int status = 0;
  while (::waitpid(guard_pid_, &status, 0) < 0 && errno == EINTR) {
  }
  guard_pid_ = -1;
  pipe_write_ = -1;
}

}  // namespace sbw
