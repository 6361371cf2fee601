#include "launch/idle_ticker.h"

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

void IdleTicker::loop() {
  sched_param none{};
  sched_setscheduler(0, SCHED_IDLE, &none);  // 0: this thread only; needs no privilege
  std::unique_lock<std::mutex> lock(mutex_);
  while (!wake_.wait_for(lock, period_, [this] { return stopping_; })) {
    lock.unlock();
    tick_();
    lock.lock();
  }
}

}  // namespace sbw
