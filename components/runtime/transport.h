#pragma once
// Transports carry samples between components. The executor only sees
// Channel<T>: publish the sample of a step, read the sample of a step.
// `local` (in-process) is here; the DDS transport implements the same
// interface in its own library, so components never change.

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "runtime/topics.h"

namespace sbw {

class ChannelBase {
 public:
  virtual ~ChannelBase() = default;
  // Why the last read() returned nullptr ("" if it simply was not there).
  virtual std::string failure() const { return {}; }
};

template <class T>
class Channel : public ChannelBase {
 public:
  // Publishes the sample stamped `step` (header already filled). False if it
  // could not be sent (failure() says why).
  virtual bool publish(const T& sample) = 0;
  // The sample of exactly `step`, or nullptr if it is not (yet) available.
  // A blocking transport may wait for it; `local` never waits.
  virtual const T* read(int64_t step) = 0;
  // Real-time read: the sample of `step` if it arrives before `deadline`,
  // else the newest sample of a step <= `step` (held), else nullptr.
  virtual const T* read_newest(int64_t step, std::chrono::steady_clock::time_point deadline) = 0;
};

class Transport {
 public:
  virtual ~Transport() = default;
  virtual std::string name() const = 0;

  // One channel per topic; producer and consumers share it.
  template <class T>
  std::shared_ptr<Channel<T>> open(const std::string& topic) {
    return std::static_pointer_cast<Channel<T>>(open_channel(topic, TopicTraits<T>::kind));
  }

  // Type-erased form of open<T>(): the channel behind `topic` for the type `kind`.
  virtual std::shared_ptr<ChannelBase> open_channel(const std::string& topic, TopicKind kind) = 0;

  // Run-control hooks around each step of the local components. A distributed
  // transport uses them to bound lookahead and to notice failed peers;
  // returning false from before_step stops the run with `error`.
  virtual bool before_step(int64_t step, std::string& error) { return true; }
  virtual void after_step(int64_t step) {}
};

}  // namespace sbw
