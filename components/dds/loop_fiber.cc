#include "dds/loop_fiber.h"

#include <boost/context/fiber.hpp>
#include <boost/context/protected_fixedsize_stack.hpp>

namespace sbw {

namespace ctx = boost::context;

struct LoopFiber::Context {
  ctx::fiber loop;    // the loop while it waits (empty once it ended)
  ctx::fiber caller;  // inside the loop: the context that resumed it
};

namespace {

// The loop's stack: as large as a thread's (8 MiB, committed as used), with a guard page.
constexpr std::size_t kStackBytes = std::size_t{8} << 20;

int64_t to_ns(SteadyClock::time_point t) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}
SteadyClock::time_point from_ns(int64_t ns) {
  return SteadyClock::time_point(std::chrono::duration_cast<SteadyClock::duration>(std::chrono::nanoseconds(ns)));
}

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

LoopFiber::LoopFiber() : context_(std::make_unique<Context>()), id_(next_fiber_id.fetch_add(1)) {}
LoopFiber::~LoopFiber() = default;

// Out of line and never inlined: see "thread's identity" in the header.
__attribute__((noinline)) bool LoopFiber::in_loop() const { return runner_.load() == std::this_thread::get_id(); }

RunOutcome LoopFiber::run(const std::function<RunOutcome()>& loop) {
  RunOutcome result;
  error_ = nullptr;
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
  for (;;) {
    try_resume(true);
    std::unique_lock<std::mutex> lock(driver_mutex_);
    // kArming first: a loop that changes its wake-up time meanwhile wakes us (wake_driver).
    armed_ns_.store(kArming);
    // Another thread runs the loop: it wakes us if the loop then wants us sooner.
    const int64_t until = wait_.load() == Wait::kRunning ? to_ns(SteadyClock::now() + std::chrono::seconds(1))
                                                         : until_ns_.load();
    armed_ns_.store(until);
    if (wait_.load() == Wait::kDone) break;
    if (!due(wait_.load(), true))
      driver_cv_.wait_until(lock, from_ns(until), [this] { return driver_woken_; });
    driver_woken_ = false;
  }
  // The loop may have ended on another thread that is still letting go of it.
  { std::lock_guard<std::mutex> ended(run_mutex_); }
  wait_.store(Wait::kIdle);
  armed_ns_.store(kArming);
  if (error_) std::rethrow_exception(error_);
  return result;
}

bool LoopFiber::due(Wait w, bool driver) const {
  switch (w) {
    case Wait::kStart: return driver;
    case Wait::kSamples:
      return arrivals_.load() != seen_arrivals_.load() || to_ns(SteadyClock::now()) >= until_ns_.load();
    case Wait::kTime: return driver && to_ns(SteadyClock::now()) >= until_ns_.load();
    default: return false;  // idle, running or ended
  }
}

void LoopFiber::try_resume(bool driver) {
  // A sample delivered while this thread runs the loop (a write the middleware
  // delivers in place): the loop looks again before it waits.
  if (in_loop()) return;
  for (;;) {
    std::unique_lock<std::mutex> run(run_mutex_, std::try_to_lock);
    if (!run.owns_lock() || !due(wait_.load(), driver)) return;
    wait_.store(Wait::kRunning);
    (driver ? by_driver_ : by_middleware_).fetch_add(1, std::memory_order_relaxed);
    if (!driver) first_run_on_this_thread();
    runner_.store(std::this_thread::get_id());
    context_->loop = std::move(context_->loop).resume();  // runs the loop until it waits or ends
    runner_.store(std::thread::id{});
    const Wait w = wait_.load();
    run.unlock();
    if (!driver) {
      const int64_t armed = armed_ns_.load();
      if (w == Wait::kDone) {
        wake_driver();
      } else if (armed == kArming || until_ns_.load() < armed) {
        driver_rearmed_.fetch_add(1, std::memory_order_relaxed);
        wake_driver();
      }
    }
    // Samples that came while we ran found the loop busy: look for them now.
    if (w != Wait::kSamples || arrivals_.load() == seen_arrivals_.load()) return;
  }
}

void LoopFiber::first_run_on_this_thread() {
  // Which fiber this thread last set itself up for (a process has one; tests
  // have many, and a new one may take the address of one destroyed before).
  thread_local uint64_t set_up_for = 0;
  if (set_up_for == id_) return;
  set_up_for = id_;
  middleware_threads_.fetch_add(1, std::memory_order_relaxed);
  if (thread_setup_) thread_setup_();
}

void LoopFiber::suspend(Wait w, SteadyClock::time_point until) {
  until_ns_.store(to_ns(until));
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
  arrivals_.fetch_add(1);
  try_resume(false);
}

void LoopFiber::wake_driver() {
  {
    std::lock_guard<std::mutex> lock(driver_mutex_);
    driver_woken_ = true;
  }
  driver_cv_.notify_one();
}

}  // namespace sbw
