#include "dds/loop_fiber.h"

#include <sys/timerfd.h>
#include <unistd.h>

#include <algorithm>
#include <boost/context/fiber.hpp>
#include <boost/context/protected_fixedsize_stack.hpp>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace sbw {

namespace ctx = boost::context;

struct LoopFiber::Context {
  ctx::fiber loop;    // the loop while it waits (empty once it ended)
  ctx::fiber caller;  // inside the loop: the context that resumed it
};

namespace {

// The loop's stack: as large as a thread's (8 MiB, committed as used), with a guard page.
constexpr std::size_t kStackBytes = std::size_t{8} << 20;

// A timer armed sooner than the loop's next time is moved later only within
// this of going off (resume_locked).
constexpr int64_t kLaterRearmHorizonNs = 10'000'000;

}  // namespace

bool loop_fibers_supported() {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  return false;
#else
  return true;
#endif
}

namespace {
std::atomic<uint64_t> next_fiber_id{1};
}  // namespace

LoopFiber::LoopFiber() : context_(std::make_unique<Context>()), id_(next_fiber_id.fetch_add(1)) {
  // steady_clock is CLOCK_MONOTONIC (libstdc++ on Linux): the loop's times arm the timer as they are.
  timer_fd_ = timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC);
  if (timer_fd_ < 0) throw std::runtime_error(std::string("timerfd_create: ") + std::strerror(errno));
}
LoopFiber::~LoopFiber() { close(timer_fd_); }

// Out of line and never inlined: see "thread's identity" in the header.
__attribute__((noinline)) bool LoopFiber::in_loop() const { return runner_.load() == std::this_thread::get_id(); }
__attribute__((noinline)) bool LoopFiber::on_middleware_thread() const {
  return in_loop() && std::this_thread::get_id() != driver_;
}

RunOutcome LoopFiber::run(const std::function<RunOutcome()>& loop) {
  RunOutcome result;
  error_ = nullptr;
  driver_ = std::this_thread::get_id();
  context_->loop = ctx::fiber(std::allocator_arg, ctx::protected_fixedsize_stack(kStackBytes),
                              [this, &loop, &result](ctx::fiber&& caller) {
                                context_->caller = std::move(caller);
                                try {
                                  result = loop();
                                } catch (const ctx::detail::forced_unwind&) {
                                  throw;  // the fiber is being destroyed: let Boost unwind it
                                } catch (...) {
                                  error_ = std::current_exception();
                                }
                                wait_.store(Wait::kDone);
                                return std::move(context_->caller);
                              });
  seen_arrivals_.store(arrivals_.load());
  until_ns_.store(0);
  wait_.store(Wait::kStart);
  bool woken = false;
  for (;;) {
    {
      // Blocks only while a middleware thread runs the loop (the timer went
      // off meanwhile): that thread sets the timer anew when the loop waits.
      std::unique_lock<std::mutex> run(run_mutex_);
      if (woken) {
        woken = false;
        armed_ns_ = kUnarmed;  // the expiry we slept for is spent; a time set since is set again
        if (wait_.load() != Wait::kDone && !due(wait_.load(), true))
          driver_idle_wakeups_.fetch_add(1, std::memory_order_relaxed);
      }
      if (wait_.load() == Wait::kDone) break;
      if (due(wait_.load(), true)) {
        if (resume_locked(true) == Wait::kDone) break;
        continue;  // samples may have come while it ran: look again
      }
      if (armed_ns_ != until_ns_.load()) arm_driver(until_ns_.load());
    }
    // A thread whose samples arrived while this one held run_mutex_ (above)
    // found it taken and left the loop to its holder: look again before
    // sleeping, or the loop waits for its timeout with samples to take.
    if (due(wait_.load(), true)) continue;
    uint64_t expirations = 0;
    while (read(timer_fd_, &expirations, sizeof expirations) < 0 && errno == EINTR) {
    }
    woken = true;
  }
  // The loop may have ended on another thread that is still letting go of it.
  {
    std::lock_guard<std::mutex> ended(run_mutex_);
    arm_driver(kUnarmed);
  }
  wait_.store(Wait::kIdle);
  if (error_) std::rethrow_exception(error_);
  return result;
}

bool LoopFiber::due(Wait w, bool driver) const {
  switch (w) {
    case Wait::kStart:
      return driver;
    case Wait::kSamples:
      return arrivals_.load() != seen_arrivals_.load() || steady_ns(SteadyClock::now()) >= until_ns_.load();
    case Wait::kTime:
      return driver && steady_ns(SteadyClock::now()) >= until_ns_.load();
    default:
      return false;  // idle, running or ended
  }
}

void LoopFiber::try_resume(bool driver) {
  // A sample delivered while this thread runs the loop (a write the middleware
  // delivers in place): the loop looks again before it waits.
  if (in_loop()) return;
  for (;;) {
    {
      std::unique_lock<std::mutex> run(run_mutex_, std::try_to_lock);
      if (!run.owns_lock()) return;  // its holder looks again once it lets go
      if (due(wait_.load(), driver)) resume_locked(driver);
    }
    // Samples that came while this thread held run_mutex_ - running the
    // loop, or only finding it not due - found it taken: look for them now.
    if (!due(wait_.load(), driver)) return;
  }
}

LoopFiber::Wait LoopFiber::resume_locked(bool driver) {
  wait_.store(Wait::kRunning);
  (driver ? by_driver_ : by_middleware_).fetch_add(1, std::memory_order_relaxed);
  if (!driver) first_run_on_this_thread();
  runner_.store(std::this_thread::get_id());
  context_->loop = std::move(context_->loop).resume();  // runs the loop until it waits or ends
  runner_.store(std::thread::id{});
  const Wait w = wait_.load();
  // The driver's next look: at the loop's time, or now if it ended (run()
  // returns). Set here, under run_mutex_, so a later runner's time is never
  // overwritten by an earlier one's.
  // A later time than the armed one is set only when the armed one is near:
  // a lockstep wait's time (now + 50 ms, moving on every step) would
  // otherwise cost a system call a step; a real-time one (the next deadline,
  // 1 ms on) replaces a wake-up.
  const int64_t at = w == Wait::kDone ? 0 : until_ns_.load();
  if (armed_ns_ == kUnarmed || at < armed_ns_) {
    if (!driver && armed_ns_ != kUnarmed) driver_rearmed_.fetch_add(1, std::memory_order_relaxed);
    arm_driver(at);
  } else if (at > armed_ns_ && armed_ns_ - steady_ns(SteadyClock::now()) < kLaterRearmHorizonNs) {
    arm_driver(at);
  }
  return w;
}

void LoopFiber::arm_driver(int64_t ns) {
  itimerspec spec{};
  if (ns != kUnarmed) {
    // A zero it_value disarms: a time at or before 1 ns goes off at once.
    const int64_t at = std::max<int64_t>(ns, 1);
    spec.it_value.tv_sec = static_cast<time_t>(at / 1'000'000'000);
    spec.it_value.tv_nsec = static_cast<long>(at % 1'000'000'000);
  }
  timerfd_settime(timer_fd_, TFD_TIMER_ABSTIME, &spec, nullptr);
  armed_ns_ = ns;
}

void LoopFiber::first_run_on_this_thread() {
  // Which fiber this thread last counted itself for (a process has one; tests
  // have many, and a new one may take the address of one destroyed before).
  thread_local uint64_t counted_for = 0;
  if (counted_for == id_) return;
  counted_for = id_;
  middleware_threads_.fetch_add(1, std::memory_order_relaxed);
  // Already set up: a middleware thread resumes the loop only from samples_arrived().
}

void LoopFiber::set_up_this_thread() {
  thread_local uint64_t set_up_for = 0;  // as counted_for above
  if (set_up_for == id_ || !has_thread_setup_.load(std::memory_order_acquire)) return;
  set_up_for = id_;
  setup_threads_.fetch_add(1, std::memory_order_relaxed);
  if (thread_setup_) thread_setup_();
}

void LoopFiber::suspend(Wait w, SteadyClock::time_point until) {
  until_ns_.store(steady_ns(until));
  wait_.store(w);
  context_->caller = std::move(context_->caller).resume();  // back to whoever resumed us
}

void LoopFiber::wait_for_samples(SteadyClock::time_point until) {
  const uint64_t arrived = arrivals_.load();
  if (arrived == seen_arrivals_.load()) suspend(Wait::kSamples, until);
  seen_arrivals_.store(arrivals_.load());  // the caller looks at everything that came until now
}

void LoopFiber::sleep_until(SteadyClock::time_point t) {
  if (SteadyClock::now() < t) suspend(Wait::kTime, t);
}

void LoopFiber::samples_arrived() {
  // A thread that takes in samples is on the loop's path even if it never
  // runs a step: the plant's receive thread takes in the torque its release
  // reads. Left at the default policy, a busier task on its CPU (the VM
  // agent at nice -10) held it while the plant's FIFO loop thread waited
  // (docs/benchmarks/distributed-experiments.md, "The plant's receive thread").
  set_up_this_thread();
  arrivals_.fetch_add(1);
  try_resume(false);
}

}  // namespace sbw
