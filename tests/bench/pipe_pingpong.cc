// The machine's floor for a round trip between two processes: one byte
// there and back over two pipes, each direction a wake-up of a blocked
// process - what a DDS sample delivery costs at the least. Prints the
// round-trip times' p50, mean and p99 in microseconds as JSON
// (scripts/bench_distributed.py runs it beside the DDS ping-pongs).
//
//   bench_pipe_pingpong [ROUND_TRIPS]   (default 20000)
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <vector>

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 20000;
  int there[2], back[2];
  if (n <= 0 || pipe(there) != 0 || pipe(back) != 0) return 2;
  const pid_t child = fork();
  if (child < 0) return 2;
  char byte = 0;
  if (child == 0) {  // pong: echo every byte until the ping end closes
    close(there[1]);
    close(back[0]);
    while (read(there[0], &byte, 1) == 1)
      if (write(back[1], &byte, 1) != 1) break;
    _exit(0);
  }
  close(there[0]);
  close(back[1]);
  std::vector<double> us(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    if (write(there[1], &byte, 1) != 1 || read(back[0], &byte, 1) != 1) return 3;
    us[static_cast<std::size_t>(i)] =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  }
  close(there[1]);
  waitpid(child, nullptr, 0);
  const double mean = std::accumulate(us.begin(), us.end(), 0.0) / n;
  std::sort(us.begin(), us.end());
  std::printf("{\"round_trips\": %d, \"p50_us\": %.2f, \"mean_us\": %.2f, \"p99_us\": %.2f}\n", n, us[n / 2], mean,
              us[static_cast<std::size_t>(0.99 * (n - 1))]);
  return 0;
}
