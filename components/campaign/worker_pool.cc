#include "campaign/worker_pool.h"

#include <fmt/format.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <deque>
#include <stdexcept>

namespace sbw::campaign {
namespace {

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

bool write_all(int fd, const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

bool read_all(int fd, void* data, std::size_t n) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t r = ::read(fd, p, n);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    p += r;
    n -= static_cast<std::size_t>(r);
  }
  return true;
}

std::string describe(int status) {
  if (WIFSIGNALED(status))
    return fmt::format("killed by signal {} ({})", WTERMSIG(status), strsignal(WTERMSIG(status)));
  return fmt::format("exited with code {} before reporting", WEXITSTATUS(status));
}

}  // namespace

WorkerPool::WorkerPool(int64_t workers, Work work)
    : work_(std::move(work)), workers_(static_cast<std::size_t>(workers)) {
  signal(SIGPIPE, SIG_IGN);  // a dead worker's pipe must not kill the coordinator
  for (std::size_t i = 0; i < workers_.size(); ++i) spawn(i);
}

WorkerPool::~WorkerPool() {
  for (std::size_t i = 0; i < workers_.size(); ++i) retire(i);
}

void WorkerPool::spawn(std::size_t i) {
  int to[2], from[2];
  if (pipe(to) != 0 || pipe(from) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);  // no worker outlives its coordinator
    close(to[1]);
    close(from[0]);
    for (const Worker& w : workers_) {  // the other workers' pipes are not ours
      if (w.to >= 0) close(w.to);
      if (w.from >= 0) close(w.from);
    }
    int64_t job;
    while (read_all(to[0], &job, sizeof job)) {
      std::string result;
      try {
        result = work_(job, static_cast<int64_t>(i));
      } catch (const std::exception& e) {
        result = std::string("!") + e.what();  // reported as a failure of the job, not a crash
      }
      const uint64_t n = result.size();
      if (!write_all(from[1], &n, sizeof n) || !write_all(from[1], result.data(), result.size())) break;
    }
    _exit(0);  // no destructors, no atexit handlers of the coordinator
  }
  close(to[0]);
  close(from[1]);
  workers_[i] = Worker{pid, to[1], from[0], -1, 0};
}

void WorkerPool::retire(std::size_t i) {
  Worker& w = workers_[i];
  if (w.pid < 0) return;
  close(w.to);
  close(w.from);
  if (w.job >= 0) kill(w.pid, SIGKILL);
  int status;
  waitpid(w.pid, &status, 0);
  w = Worker{};
}

void WorkerPool::hand_out(std::deque<int64_t>& queue, const std::atomic<bool>* stop) {
  for (std::size_t i = 0; i < workers_.size() && !queue.empty(); ++i) {
    if (workers_[i].job >= 0) continue;
    if (stop != nullptr && stop->load()) return;
    const int64_t job = queue.front();
    if (!write_all(workers_[i].to, &job, sizeof job)) {  // it died idle: replace it and retry
      retire(i);
      spawn(i);
      if (!write_all(workers_[i].to, &job, sizeof job)) throw std::runtime_error("cannot start a worker");
    }
    queue.pop_front();
    workers_[i].job = job;
    workers_[i].started = now_s();
    ++running_;
  }
}

JobResult WorkerPool::finish(std::size_t i, JobResult::How how, std::string result, std::string why) {
  Worker& w = workers_[i];
  JobResult r;
  r.job = w.job;
  r.worker = static_cast<int64_t>(i);
  r.how = how;
  r.result = std::move(result);
  r.why = std::move(why);
  r.wall_seconds = now_s() - w.started;
  w.job = -1;
  --running_;
  return r;
}

void WorkerPool::replace(std::size_t i, std::string& why, bool kill_it) {
  Worker& w = workers_[i];
  if (kill_it) kill(w.pid, SIGKILL);
  int status = 0;
  waitpid(w.pid, &status, 0);
  if (why.empty()) why = describe(status);
  close(w.to);
  close(w.from);
  w.pid = -1;
  w.to = w.from = -1;
}

// Waits up to 50 ms for results; ends the jobs that reported, died, ran past the limit or were stopped.
void WorkerPool::watch(double time_limit_s, const std::function<void(const JobResult&)>& done,
                       const std::atomic<bool>* stop) {
  std::vector<pollfd> fds;
  std::vector<std::size_t> who;
  for (std::size_t i = 0; i < workers_.size(); ++i)
    if (workers_[i].job >= 0) {
      fds.push_back({workers_[i].from, POLLIN, 0});
      who.push_back(i);
    }
  poll(fds.data(), fds.size(), 50);
  for (std::size_t f = 0; f < fds.size(); ++f) {
    const std::size_t i = who[f];
    Worker& w = workers_[i];
    if (fds[f].revents != 0) {
      uint64_t n = 0;
      std::string result;
      bool ok = read_all(w.from, &n, sizeof n);
      if (ok) {
        result.resize(n);
        ok = read_all(w.from, result.data(), n);
      }
      if (ok) {
        done(finish(i, JobResult::How::kDone, std::move(result), ""));
      } else {  // the worker died in the job
        std::string why;
        replace(i, why, false);
        done(finish(i, JobResult::How::kCrashed, "", why));
        spawn(i);
      }
      continue;
    }
    const bool stopping = stop != nullptr && stop->load();
    if (stopping || now_s() - w.started > time_limit_s) {
      std::string why = stopping ? "interrupted" : fmt::format("over the run time limit of {} s", time_limit_s);
      replace(i, why, true);
      done(finish(i, stopping ? JobResult::How::kInterrupted : JobResult::How::kTimeout, "", why));
      spawn(i);
    }
  }
}

void WorkerPool::run(const std::vector<int64_t>& jobs, double time_limit_s,
                     const std::function<void(const JobResult&)>& done, const std::atomic<bool>* stop) {
  std::deque<int64_t> queue(jobs.begin(), jobs.end());
  running_ = 0;
  hand_out(queue, stop);
  while (running_ > 0) {
    watch(time_limit_s, done, stop);
    hand_out(queue, stop);
  }
}

}  // namespace sbw::campaign
