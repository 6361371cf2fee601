#pragma once
// A pool of worker processes (fork): each takes a job number from a pipe,
// runs it, and sends back its result (a line of text). A job whose worker dies
// (a signal, an abort) is reported crashed, one that runs past the time limit
// is killed and reported timed out; the worker is replaced and the other jobs
// go on. Workers are forked from this process, so they share its state as it
// was at the fork (the campaign, its runs) and need nothing else.

#include <sys/types.h>

#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <vector>

namespace sbw::campaign {

struct JobResult {
  int64_t job = 0;
  int64_t worker = 0;  // 0 .. workers-1
  enum class How { kDone, kCrashed, kTimeout, kInterrupted } how = How::kDone;
  std::string result;  // kDone: what the job returned
  std::string why;     // kCrashed: "killed by signal 6 (Aborted)"
  double wall_seconds = 0;
};

class WorkerPool {
 public:
  // `work(job, worker)` runs in a worker process and returns the job's result.
  using Work = std::function<std::string(int64_t job, int64_t worker)>;
  WorkerPool(int64_t workers, Work work);
  ~WorkerPool();  // ends the workers
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Runs `jobs` (any order of completion); `done` is called in this process
  // for each as it ends. Stops handing out jobs when *stop becomes true (the
  // running ones are killed and reported interrupted).
  void run(const std::vector<int64_t>& jobs, double time_limit_s, const std::function<void(const JobResult&)>& done,
           const std::atomic<bool>* stop = nullptr);

 private:
  struct Worker {
    pid_t pid = -1;
    int to = -1, from = -1;  // pipes: jobs to it, results from it
    int64_t job = -1;        // running, or -1
    double started = 0;
  };
  void spawn(std::size_t i);
  void retire(std::size_t i);
  // One pass of run(): jobs to the idle workers; the end of a job (its result, a crash, the time limit, a stop).
  void hand_out(std::deque<int64_t>& queue, const std::atomic<bool>* stop);
  JobResult finish(std::size_t i, JobResult::How how, std::string result, std::string why);
  // A worker gone (died, or killed here): reaped, its pipes closed; a new one in its place.
  void replace(std::size_t i, std::string& why, bool kill_it);
  void watch(double time_limit_s, const std::function<void(const JobResult&)>& done, const std::atomic<bool>* stop);
  std::size_t running_ = 0;

  Work work_;
  std::vector<Worker> workers_;
};

}  // namespace sbw::campaign
