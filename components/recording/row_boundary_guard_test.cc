// RowBoundaryGuard: a writer killed with SIGKILL in the middle of a row
// leaves a file that ends at its last complete row; a writer that releases
// the guard keeps every byte, even an unterminated tail.
#include "recording/row_boundary_guard.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

namespace sbw {
namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string temp_path(const char* name) {
  return std::string(::testing::TempDir()) + "/" + name + "_" + std::to_string(::getpid());
}

// In a child process: open `path`, guard it, write `text`, then die by
// SIGKILL (kill = true) or release the guard and exit. commit >= 0: tell the
// guard the file is whole up to that length first.
void write_in_child(const std::string& path, const std::string& text, bool kill, int64_t commit = -1) {
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) _exit(2);
    RowBoundaryGuard guard(fd);
    if (::write(fd, text.data(), text.size()) != static_cast<ssize_t>(text.size())) _exit(3);
    if (commit >= 0) guard.commit(static_cast<uint64_t>(commit));
    if (kill) ::raise(SIGKILL);
    guard.release();
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  if (kill) {
    ASSERT_TRUE(WIFSIGNALED(status));
  } else {
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
}

// The guard acts after its writer is gone: poll until the file stops changing.
std::string settled(const std::string& path, const std::string& expected) {
  std::string now = read_all(path);
  for (int i = 0; i < 200 && now != expected; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    now = read_all(path);
  }
  return now;
}

TEST(RowBoundaryGuard, KilledWriterLeavesTheLastCompleteRow) {
  const std::string path = temp_path("guard_kill");
  write_in_child(path, "a,b\n1,2\n3,4\n5,", true);
  EXPECT_EQ(settled(path, "a,b\n1,2\n3,4\n"), "a,b\n1,2\n3,4\n");
  ::unlink(path.c_str());
}

TEST(RowBoundaryGuard, KilledWriterLeavesTheLastCommittedLength) {
  const std::string path = temp_path("guard_commit");
  // Binary records (an MCAP chunk) need not end in a newline: the committed length counts.
  write_in_child(path, std::string("HEAD\nER") + "CHUNK-IN-PROGRESS\n", true, 7);
  EXPECT_EQ(settled(path, "HEAD\nER"), "HEAD\nER");
  ::unlink(path.c_str());
}

TEST(RowBoundaryGuard, ReleasedGuardLeavesTheFileAlone) {
  const std::string path = temp_path("guard_release");
  write_in_child(path, "a,b\n1,2\n3,", false);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(read_all(path), "a,b\n1,2\n3,");  // released: even a tail without newline stays
  ::unlink(path.c_str());
}

TEST(RowBoundaryGuard, TruncatesAcrossBlocksAndWithoutAnyNewline) {
  const std::string path = temp_path("guard_blocks");
  const std::string row = "0123456789\n";
  const std::string tail(200000, 'x');  // longer than the guard's 64 KiB read block
  {
    std::ofstream out(path, std::ios::binary);
    out << row << tail;
  }
  int fd = ::open(path.c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  EXPECT_TRUE(truncate_to_last_newline(fd));
  ::close(fd);
  EXPECT_EQ(read_all(path), row);
  {
    std::ofstream out(path, std::ios::binary);
    out << "no newline at all";
  }
  fd = ::open(path.c_str(), O_RDWR);
  EXPECT_TRUE(truncate_to_last_newline(fd));
  ::close(fd);
  EXPECT_EQ(read_all(path), "");
  ::unlink(path.c_str());
}

}  // namespace
}  // namespace sbw
