#include "app/idle_ticker.h"

#include <sched.h>

#include <utility>

namespace sbw {

IdleTicker::IdleTicker(std::function<void()> tick, std::chrono::milliseconds period)
    : tick_(std::move(tick)), period_(period), thread_([this] { loop(); }) {}

IdleTicker::~IdleTicker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

bool IdleTicker::idle() const {
  while (idle_.load() < 0) std::this_thread::yield();
  return idle_.load() == 1;
}

void IdleTicker::loop() {
  sched_param none{};
  idle_ = sched_setscheduler(0, SCHED_IDLE, &none) == 0 ? 1 : 0;  // 0: this thread only
  std::unique_lock<std::mutex> lock(mutex_);
  while (!wake_.wait_for(lock, period_, [this] { return stopping_; })) {
    lock.unlock();
    tick_();
    lock.lock();
  }
}

}  // namespace sbw
