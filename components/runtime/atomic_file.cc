#include "runtime/atomic_file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <utility>

namespace sbw {

namespace {

[[noreturn]] void fail_writing(const std::string& path, const std::string& tmp, const char* what) {
  const int e = errno;
  ::unlink(tmp.c_str());
  throw FileWriteError(fmt::format("cannot write {}: {} ({})", path, std::strerror(e), what));
}

// All of `content` from the start of `fd` (a short write is retried; one
// that writes nothing is a full disk); on failure closes `fd` and throws.
void write_all(int fd, const std::string& content, const std::string& path, const std::string& tmp) {
  for (std::size_t done = 0; done < content.size();) {
    const ssize_t n = ::pwrite(fd, content.data() + done, content.size() - done, static_cast<off_t>(done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = ENOSPC;
      const int e = errno;
      ::close(fd);
      errno = e;
      fail_writing(path, tmp, "write");
    }
    done += static_cast<std::size_t>(n);
  }
}

}  // namespace

void write_file_atomically(const std::string& path, const std::string& content) {
  const std::string tmp = fmt::format("{}.tmp.{}", path, getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail_writing(path, tmp, "create");
  write_all(fd, content, path, tmp);
  if (::close(fd) != 0) fail_writing(path, tmp, "close");
  commit_file(tmp, path);
}

void commit_file(const std::string& tmp, const std::string& path) {
  const int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail_writing(path, tmp, "open");
  if (::fsync(fd) != 0) {
    const int e = errno;
    ::close(fd);
    errno = e;
    fail_writing(path, tmp, "fsync");
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail_writing(path, tmp, "rename");
  // The rename itself is durable once the directory is synced.
  std::string dir = std::filesystem::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

ReservedFile::ReservedFile(std::string path, std::size_t bytes)
    : path_(std::move(path)), reserve_(reserve_of(path_)), bytes_(bytes) {
  fd_ = ::open(reserve_.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) return;
  if (::posix_fallocate(fd_, 0, static_cast<off_t>(bytes_)) != 0) {  // no space even now: write() falls back
    ::close(fd_);
    ::unlink(reserve_.c_str());
    fd_ = -1;
  }
}

ReservedFile::~ReservedFile() {
  if (fd_ < 0) return;
  ::close(fd_);
  ::unlink(reserve_.c_str());
}

void ReservedFile::write(const std::string& content) {
  if (fd_ < 0 || content.size() > bytes_) {
    write_file_atomically(path_, content);
    return;
  }
  const int fd = fd_;
  fd_ = -1;
  // Into the blocks set aside: no allocation, so no ENOSPC; then cut to size.
  write_all(fd, content, path_, reserve_);
  if (::ftruncate(fd, static_cast<off_t>(content.size())) != 0) {
    const int e = errno;
    ::close(fd);
    errno = e;
    fail_writing(path_, reserve_, "truncate");
  }
  if (::close(fd) != 0) fail_writing(path_, reserve_, "close");
  commit_file(reserve_, path_);
}

}  // namespace sbw
