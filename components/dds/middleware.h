#pragma once
// What the DDS transport (dds/dds_transport.h: channels, the start barrier,
// run control) needs from a DDS implementation: writers and readers of
// type-erased samples, their match counts and waits. Two implementations,
// chosen per process by `dds.implementation` (and `dds.process_implementation`):
// eProsima Fast DDS (dds/fastdds_middleware.h, the default) and Eclipse
// Cyclone DDS (dds/cyclonedds_middleware.h). Both put the same bytes on the
// wire (plain CDR of the IDL types, topic names `sbw_<topic>`), so one run
// may mix them.

#include <functional>
#include <memory>
#include <string>

#include "deployment/deployment.h"
#include "runtime/process_plan.h"
#include "dds/rtps_ports.h"
#include "runtime/topic_type.h"

namespace sbw {

// Data topics: reliable, keep-all (bounded), volatile. Progress (run
// control): reliable, the newest sample per writer, transient local - a
// peer that matches late still gets it.
enum class TopicKind { kData, kProgress };

class MiddlewareWriter {
 public:
  virtual ~MiddlewareWriter() = default;
  // False if the sample could not be sent (history full and the readers not
  // acknowledging within the input timeout).
  virtual bool write(const void* sample) = 0;
  // Sends what write() held back (dds.batch_writes, data topics): the
  // transport calls it before the process waits for anything. Progress
  // samples are never held back.
  virtual void flush() {}
  virtual int matched_readers() = 0;
  // Until every matched reader has acknowledged every sample, at most `seconds`.
  virtual void wait_for_acknowledgments(double seconds) = 0;
  // How often a write blocked waiting for acknowledgments, and for how long
  // in all ({-1, 0}: the implementation does not say). A write that blocks
  // on a receive thread (dds.step_on_receive) blocks the very thread that
  // would process the acknowledgments.
  struct Throttling {
    int64_t writes = -1;
    double seconds = 0;
  };
  virtual Throttling throttling() { return {}; }
};

struct WriterMatch {
  int current = 0;  // writers matched now
  int total = 0;    // writers ever matched
};

class MiddlewareReader {
 public:
  virtual ~MiddlewareReader() = default;
  // Takes the next sample with valid data into `sample` (created by the
  // topic type); false if none is waiting.
  virtual bool take(void* sample) = 0;
  // Returns when a sample may be waiting, or after `seconds`.
  virtual void wait(double seconds) = 0;
  virtual WriterMatch matched_writers() = 0;
  // Calls `callback` on a thread of the middleware whenever samples arrived
  // (they can be taken then); set once, before the run. It must not block:
  // dds/loop_fiber.h runs the step loop in it.
  virtual void on_samples(std::function<void()> callback) = 0;
};

class Middleware {
 public:
  virtual ~Middleware() = default;
  virtual std::string name() const = 0;  // "fastdds" | "cyclonedds"
  // Every reader discards a sample whose header's run id is not the plan's
  // as it arrives, on the middleware's receive path - before it takes a
  // place in the reader's history or costs the step loop anything (a flood
  // of another run's samples, a forger who does not know this launch's
  // nonce). How many, over all readers so far:
  virtual int64_t foreign_samples_discarded() const = 0;
  // Whether data writers hold their samples until flush() (dds.batch_writes).
  virtual bool batches_writes() const { return false; }
  // Topic `sbw_<topic>`. Throw std::runtime_error naming the topic (and, under
  // DDS Security, the permission that is missing).
  virtual std::unique_ptr<MiddlewareWriter> create_writer(const std::string& topic, const TopicType& type,
                                                          TopicKind kind) = 0;
  virtual std::unique_ptr<MiddlewareReader> create_reader(const std::string& topic, const TopicType& type,
                                                          TopicKind kind) = 0;
};

// The participant of `plan.self` in the implementation the deployment gives
// it; throws std::runtime_error if it cannot start.
std::unique_ptr<Middleware> create_middleware(const DdsSettings& settings, const ProcessPlan& plan);

// Samples a data writer's history holds: a sample leaves it when every
// reader has acknowledged it, which happens on heartbeats (every 100 ms);
// it must hold more than 100 ms of steps at the fastest lockstep rate.
constexpr int kDataHistory = 4096;

// In real time a data topic keeps the newest samples only (KEEP_LAST), and a
// reader's cache (dds_transport.cc) as many: half a second at 1 kHz, the
// longest stall after which a reader behind its producer still finds every
// sample of the steps it missed (docs/benchmarks/distributed-experiments.md, "A stall of the whole
// loop"). Not every unacknowledged one (KEEP_ALL): a reader that died
// acknowledges nothing until its lease ends, and a KEEP_ALL writer blocks
// once kDataHistory samples wait for it - the rig's plant stopped seconds
// after the ECU was killed. Not 4096 either: the lease's end, dropping that
// many unacknowledged samples, held the Fast DDS writer for tens of
// milliseconds (docs/benchmarks/distributed-experiments.md, "A dead reader's
// acknowledgments"). Lockstep waits for every sample and keeps KEEP_ALL.
constexpr int kRealtimeDataHistory = 512;

}  // namespace sbw
