// The machine's floor for a real-time chain of processes: the shape of the
// seven-process loop (plant -> sensor -> observer -> controller -> fault
// injector -> plant: a release and five hops a period) with nothing but a
// byte over a pipe per hop. The first process is released at t0 + k T
// (absolute sleeps, as the loop's) and passes a byte along the ring; the
// chain's latency is the time from its release until the byte is back.
// A period whose chain is not back by the next release is a miss - what the
// loop's plant counts when the torque of the step before is not there.
// cyclictest measures one thread woken by its own CPU's timer; this measures
// what a chain pays in wake-ups of other processes, often on the other CPU.
// Prints JSON (scripts/bench_distributed.py runs it beside the loop):
//
//   bench_pipe_chain [PERIODS] [HOPS] [PERIOD_US] [LOCK_MEMORY]   (defaults 20000, 5, 1000, 0)
//
// LOCK_MEMORY 1: every process of the chain locks its memory (mlockall, as
// cyclictest -m and realtime.lock_memory do; locks are not inherited by fork).
#include <sys/mman.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

void sleep_until_ns(int64_t t) {
  timespec ts{static_cast<time_t>(t / 1'000'000'000), static_cast<long>(t % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int periods = argc > 1 ? std::atoi(argv[1]) : 20000;
  const int hops = argc > 2 ? std::atoi(argv[2]) : 5;
  const int64_t period_ns = int64_t{argc > 3 ? std::atoi(argv[3]) : 1000} * 1000;
  const bool lock_memory = argc > 4 && std::atoi(argv[4]) != 0;
  const auto lock = [lock_memory] { return !lock_memory || mlockall(MCL_CURRENT | MCL_FUTURE) == 0; };
  if (periods <= 0 || hops < 2 || period_ns <= 0) return 2;
  // pipes[i]: from process i to process (i + 1) % hops; process 0 is the releaser.
  std::vector<int> read_end(static_cast<std::size_t>(hops)), write_end(static_cast<std::size_t>(hops));
  for (int i = 0; i < hops; ++i) {
    int fds[2];
    if (pipe(fds) != 0) return 2;
    read_end[static_cast<std::size_t>(i)] = fds[0];
    write_end[static_cast<std::size_t>(i)] = fds[1];
  }
  std::vector<pid_t> children;
  for (int i = 1; i < hops; ++i) {
    const pid_t child = fork();
    if (child < 0) return 2;
    if (child == 0) {  // hop i: forward every byte from i-1 to i+1 until its input closes
      if (!lock()) _exit(4);
      char byte = 0;
      const int in = read_end[static_cast<std::size_t>(i - 1)], out = write_end[static_cast<std::size_t>(i)];
      // Only its own two ends: the first process's close must reach the next as an end of file.
      for (int j = 0; j < hops; ++j) {
        if (read_end[static_cast<std::size_t>(j)] != in) close(read_end[static_cast<std::size_t>(j)]);
        if (write_end[static_cast<std::size_t>(j)] != out) close(write_end[static_cast<std::size_t>(j)]);
      }
      while (read(in, &byte, 1) == 1)
        if (write(out, &byte, 1) != 1) break;
      _exit(0);
    }
    children.push_back(child);
  }
  for (int j = 0; j < hops; ++j) {  // ours: write to hop 1, read from the last
    if (j != hops - 1) close(read_end[static_cast<std::size_t>(j)]);
    if (j != 0) close(write_end[static_cast<std::size_t>(j)]);
  }
  std::vector<double> latency_us(static_cast<std::size_t>(periods));
  if (!lock()) return 4;
  const int64_t t0 = now_ns() + 20'000'000;
  int misses = 0;
  char byte = 0;
  for (int k = 0; k < periods; ++k) {
    const int64_t release = t0 + k * period_ns;
    sleep_until_ns(release);
    if (write(write_end[0], &byte, 1) != 1 || read(read_end[static_cast<std::size_t>(hops - 1)], &byte, 1) != 1)
      return 3;
    const int64_t back = now_ns();
    latency_us[static_cast<std::size_t>(k)] = static_cast<double>(back - release) * 1e-3;
    if (back > release + period_ns) ++misses;
  }
  close(write_end[0]);
  for (pid_t c : children) waitpid(c, nullptr, 0);
  const auto later_than = [&](double us) {
    return static_cast<double>(std::count_if(latency_us.begin(), latency_us.end(), [us](double v) { return v > us; })) /
           periods;
  };
  const double over_500 = later_than(500.0);
  std::sort(latency_us.begin(), latency_us.end());
  std::printf(
      "{\"periods\": %d, \"hops\": %d, \"period_us\": %lld, \"p50_us\": %.1f, \"p99_us\": %.1f, \"max_us\": %.1f, "
      "\"later_than_500us\": %.6f, \"misses\": %d, \"miss_rate\": %.6f, \"lock_memory\": %s}\n",
      periods, hops, static_cast<long long>(period_ns / 1000), latency_us[static_cast<std::size_t>(periods / 2)],
      latency_us[static_cast<std::size_t>(0.99 * (periods - 1))], latency_us.back(), over_500, misses,
      static_cast<double>(misses) / periods, lock_memory ? "true" : "false");
  return 0;
}
