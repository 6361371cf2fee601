#pragma once
// Keeps a file that grows by whole records (CSV rows, MCAP chunks) ending at
// a record boundary even when the writing process is killed with SIGKILL:
// the last newline, or the last length the writer
// committed (commit()) if it ever did.
//
// A SIGKILL can stop a large write() part-way (the kernel checks for a fatal
// signal between pages), leaving half a row that no handler can remove. So
// the guard forks a tiny process that shares the file's descriptor and waits
// on a socket: when the writer closes cleanly it says so and the guard exits;
// when the socket reaches end-of-file without that word - the writer died, by
// any cause - the guard cuts the file back to its last newline and exits.
// The guard process uses only system calls after fork (safe in a
// multithreaded parent), ignores stop signals sent to the process group and
// closes every other inherited descriptor (a domain lock, another guard's pipe).

#include <sys/types.h>

#include <cstdint>

namespace sbw {

class RowBoundaryGuard {
 public:
  // Starts guarding `fd` (opened O_RDWR: the guard reads the tail). Throws std::runtime_error if
  // the guard process cannot be started.
  explicit RowBoundaryGuard(int fd);
  ~RowBoundaryGuard();
  RowBoundaryGuard(const RowBoundaryGuard&) = delete;
  RowBoundaryGuard& operator=(const RowBoundaryGuard&) = delete;

  // The file is whole up to `length` bytes: after a kill the guard cuts it
  // back to the last length committed (instead of to its last newline).
  void commit(uint64_t length);
  // The file is complete: the guard exits without touching it. Idempotent.
  void release();

 private:
  pid_t guard_pid_ = -1;
  int pipe_write_ = -1;
};

// Cuts the file behind `fd` back to just after its last '\n' (or to empty if
// it has none). Only system calls: callable in a forked child. Returns false
// if a call failed.
bool truncate_to_last_newline(int fd);

}  // namespace sbw
