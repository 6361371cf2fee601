#include "dds/dds_transport.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "dds/loop_fiber.h"
#include "dds/middleware.h"
#include "runtime/text_file.h"
#include "runtime/topic_type.h"

// Run control is a topic of this library only.
SBW_TOPIC(sbw::msg, StepProgress, state)

namespace sbw {

using Clock = std::chrono::steady_clock;

namespace {

template <class TimePoint>
double seconds_until(TimePoint deadline) {
  return std::max(0.0, std::chrono::duration<double>(deadline - Clock::now()).count());
}

// A step begun after its deadline, run by the receive thread, waits this long
// for what that thread has received meanwhile (read_newest): without it a
// process far behind its producer skips every step it is behind on, with
// too short a wait it still skips runs of them (test
// Realtime.AProcessFarBehindItsProducerStillGets...). It is spent only while
// neither the sample nor a later one has come.
constexpr std::chrono::microseconds kReceivedDeliveryWait{1000};

// How long the barrier holds after readers outside the run matched (connect()).
constexpr std::chrono::milliseconds kOutsideSettle{500};

constexpr uint8_t kRunning = 0, kCompleted = 1, kDiverged = 2, kFailed = 3;

// A sample owned by a cache, created and destroyed through its topic type.
class OwnedSample {
 public:
  OwnedSample(const TopicType& type, void* sample) : type_(&type), sample_(sample) {}
  OwnedSample(OwnedSample&& o) noexcept : type_(o.type_), sample_(o.sample_) { o.sample_ = nullptr; }
  OwnedSample& operator=(OwnedSample&& o) noexcept {
    std::swap(type_, o.type_);
    std::swap(sample_, o.sample_);
    return *this;
  }
  ~OwnedSample() {
    if (sample_ != nullptr) type_->destroy(sample_);
  }
  const void* get() const { return sample_; }

 private:
  const TopicType* type_;
  void* sample_;
};

}  // namespace

// ---------------------------------------------------------------------------
struct DdsTransport::Impl {
  DdsSettings settings;
  ProcessPlan plan;
  // dds.step_on_receive: the loop, resumed by the middleware's threads. Outlives
  // the middleware, whose threads may call it until they are gone.
  std::unique_ptr<LoopFiber> fiber;
  std::unique_ptr<Middleware> middleware;  // declared before the endpoints: destroyed after every one

  // Run control: ready, end and failure on `progress`, which every process
  // reads. The running step reports of lockstep go on a topic of their own
  // per reporter, `steps_<process>` (steps_topic), read only by the peers
  // that wait for it: on `progress` every report woke every peer, most of
  // which never wanted it.
  std::unique_ptr<MiddlewareWriter> progress_writer;
  std::unique_ptr<MiddlewareReader> progress_reader;
  std::unique_ptr<MiddlewareWriter> steps_writer;  // if a peer waits for us (plan.reports_progress)
  std::map<std::string, std::unique_ptr<MiddlewareReader>> steps_readers;  // of plan.lookahead_peers
  struct PeerState {
    int64_t step = -2;  // -2: not heard of yet; -1: ready
    uint8_t state = kRunning;
    std::string message;
  };
  std::map<std::string, PeerState> peer_states;
  std::string peer_failure;  // first failure a peer reported
  std::string failed_peer;

  // Data endpoints, for the barrier and the drain.
  struct Endpoint {
    std::string topic;
    std::unique_ptr<MiddlewareWriter> writer;
    std::unique_ptr<MiddlewareReader> reader;
    std::vector<std::string> expected_readers;
    int outside_readers = 0;  // dds.wait_for_readers: readers outside the run to wait for
    std::string producer;
  };
  std::vector<Endpoint> endpoints;
  std::map<std::string, std::shared_ptr<Channel>> channels;

  // Data writers written since the process last waited (dds.batch_writes:
  // their samples may still be held; middleware.h). Only kept where the
  // middleware holds writes back: elsewhere a write has left already.
  bool batches_writes = false;
  std::vector<MiddlewareWriter*> unflushed;
  int64_t batched_samples = 0, batch_sends = 0;

  int64_t rejected = 0;
  std::string first_rejection;
  int64_t progress_write_failures = 0;

  Impl(const DdsSettings& s, const ProcessPlan& p) : settings(s), plan(p) {}

  bool stop_requested() const { return plan.stop != nullptr && plan.stop->load(); }

  // True if the calling code is the step loop running as a fiber (step_on_receive).
  bool in_fiber() const { return fiber != nullptr && fiber->in_loop(); }
  bool on_middleware_thread() const { return fiber != nullptr && fiber->on_middleware_thread(); }

  // Returns when a sample may have arrived, or at `until` (at the latest
  // 50 ms from now). In the loop (step_on_receive) it suspends the loop
  // instead of blocking a thread. Absolute, not seconds: the fiber's wake-up
  // time must be the deadline to the nanosecond, or the next release looks
  // sooner than what the driver is armed for and it is woken to re-arm.
  void wait_until(MiddlewareReader& reader, Clock::time_point until) {
    flush_writes();
    until = std::min(until, Clock::now() + std::chrono::milliseconds(50));
    if (in_fiber())
      fiber->wait_for_samples(until);
    else
      reader.wait(seconds_until(until));
  }

  void wrote(MiddlewareWriter* writer) {
    if (!batches_writes) return;
    ++batched_samples;
    if (std::find(unflushed.begin(), unflushed.end(), writer) == unflushed.end()) unflushed.push_back(writer);
  }
  // Before every wait: what this process wrote leaves now. A peer may be
  // waiting for it, and while we wait nothing else would send it.
  void flush_writes() {
    for (MiddlewareWriter* w : unflushed) w->flush();
    batch_sends += static_cast<int64_t>(unflushed.size());
    unflushed.clear();
  }

  // A reader whose samples resume the loop.
  std::unique_ptr<MiddlewareReader> watched(std::unique_ptr<MiddlewareReader> reader) {
    if (fiber != nullptr) reader->on_samples([f = fiber.get()] { f->samples_arrived(); });
    return reader;
  }

  bool valid_header(const msg::SampleHeader& h, const std::string& topic) {
    if (h.run_id() == plan.run_id && h.deployment_hash() == plan.deployment_hash) return true;
    reject(fmt::format("topic '{}': sample from '{}' of another run or deployment (hash {:016x}, ours {:016x})", topic,
                       h.producer().to_string(), h.deployment_hash(), plan.deployment_hash));
    return false;
  }

  void reject(const std::string& why) {
    ++rejected;
    if (first_rejection.empty()) first_rejection = why;
  }

  // Takes every progress sample waiting; remembers the first peer failure.
  void poll_progress() {
    msg::StepProgress p;
    for (auto& [peer, reader] : steps_readers)
      while (reader->take(&p)) {
        if (!valid_header(p.header(), steps_topic(peer))) continue;
        if (p.header().producer().to_string() != peer) {
          reject(
              fmt::format("topic '{}': step report from '{}'", steps_topic(peer), p.header().producer().to_string()));
          continue;
        }
        PeerState& st = peer_states[peer];
        st.step = std::max(st.step, p.header().step());
      }
    while (progress_reader->take(&p)) {
      if (!valid_header(p.header(), "progress")) continue;
      const std::string peer = p.header().producer().to_string();
      PeerState& s = peer_states[peer];
      if (p.header().step() >= s.step) s.step = p.header().step();
      s.state = p.state();
      s.message = p.message().to_string();
      if (p.state() >= kDiverged && peer_failure.empty()) {
        peer_failure = fmt::format("peer '{}' stopped at step {}: {}", peer, p.header().step() + 1, s.message);
        failed_peer = peer;
      }
    }
  }

  RunOutcome peer_failed(int64_t step) const {
    return RunOutcome::failure(FailureKind::kPeerFailed, step, plan.self, peer_failure, failed_peer);
  }

  // After a peer failed at step s (it completed 0 .. s-1), the run's results
  // are steps 0 .. s-1: every process completes those it can, and none runs
  // step s or later. The earliest such s over the failed peers (or none).
  int64_t first_failed_step() const {
    int64_t s = std::numeric_limits<int64_t>::max();
    for (const auto& [name, st] : peer_states)
      if (st.state >= kDiverged) s = std::min(s, st.step + 1);
    return s;
  }

  // A peer that has ended and will never publish `step`.
  bool never_publishes(const std::string& process, int64_t step) const {
    auto it = peer_states.find(process);
    return it != peer_states.end() && it->second.state != kRunning && it->second.step < step;
  }

  void publish_progress(int64_t step, uint8_t state, const std::string& message) {
    const msg::StepProgress p = progress_sample(step, state, message);
    if (!progress_writer->write(&p)) ++progress_write_failures;
  }

  void publish_step(int64_t step) {
    const msg::StepProgress p = progress_sample(step, kRunning, "");
    if (!steps_writer->write(&p)) ++progress_write_failures;
  }

  msg::StepProgress progress_sample(int64_t step, uint8_t state, const std::string& message) const {
    msg::StepProgress p;
    p.header().run_id(plan.run_id);
    p.header().deployment_hash(plan.deployment_hash);
    p.header().producer(plan.self);
    p.header().step(step);
    p.state(state);
    p.message(message.substr(0, 255));
    return p;
  }
};

// ---------------------------------------------------------------------------
namespace {

// One topic of one process: local cache, optional writer, optional reader.
class DdsChannel final : public Channel {
 public:
  DdsChannel(DdsTransport::Impl& impl, const TopicType& type, std::string topic, MiddlewareWriter* writer,
             MiddlewareReader* reader, std::string producer, std::string producer_process)
      : impl_(impl),
        type_(type),
        topic_(std::move(topic)),
        writer_(writer),
        reader_(reader),
        producer_(std::move(producer)),
        producer_process_(std::move(producer_process)),
        scratch_(type, type.create()) {}

  const TopicType& type() const override { return type_; }

  bool publish(const void* sample) override {
    const int64_t step = type_.header(sample).step();
    void* copy = type_.create();
    type_.copy(sample, copy);
    store(step, OwnedSample(type_, copy));
    if (writer_ == nullptr) return true;
    impl_.wrote(writer_);
    if (writer_->write(sample)) return true;
    failure_ = RunOutcome::failure(
        FailureKind::kPublishFailed, step, impl_.plan.self,
        fmt::format("DDS write of step {} failed or timed out after {} s (history full, readers not acknowledging)",
                    step, impl_.settings.input_timeout));
    return false;
  }

  const void* read(int64_t step) override {
    failure_ = {};
    if (const void* s = find(step)) return s;
    if (reader_ == nullptr) return nullptr;
    const auto deadline = Clock::now() + steady_seconds(impl_.settings.input_timeout);
    for (;;) {
      take_all();
      if (const void* s = find(step)) return s;
      impl_.poll_progress();
      // A failed peer does not end this read while the sample can still come:
      // the steps before the failure are completed everywhere.
      if (!impl_.peer_failure.empty() &&
          (impl_.never_publishes(producer_process_, step) || step >= impl_.first_failed_step())) {
        failure_ = impl_.peer_failed(step);
        return nullptr;
      }
      if (impl_.stop_requested()) {
        failure_ =
            RunOutcome::failure(FailureKind::kInterrupted, step, impl_.plan.self, "interrupted (stop requested)");
        return nullptr;
      }
      const WriterMatch matched = reader_->matched_writers();
      if (matched.current == 0 && matched.total > 0) {
        failure_ =
            RunOutcome::failure(FailureKind::kPeerLost, step, impl_.plan.self,
                                fmt::format("'{}' is gone (its DDS participant was lost)", producer_), producer_);
        return nullptr;
      }
      const auto now = Clock::now();
      if (now >= deadline) {
        failure_ =
            RunOutcome::failure(FailureKind::kInputTimeout, step, impl_.plan.self,
                                fmt::format("nothing arrived for {} s", impl_.settings.input_timeout), producer_);
        return nullptr;
      }
      impl_.wait_until(*reader_, deadline);
    }
  }

  const void* read_newest(int64_t step, Clock::time_point deadline) override {
    failure_ = {};
    if (reader_ != nullptr) {
      bool waited = false, extended = false;
      for (;;) {
        take_all();
        if (find(step) != nullptr) break;
        // A later step is here: the producer did not publish this one (samples come in order).
        if (!cache_.empty() && cache_.rbegin()->first > step) break;
        const auto now = Clock::now();
        if (impl_.stop_requested()) break;
        if (!waited && now < deadline) late_wait_expired_ = false;  // on time again
        if (now >= deadline) {
          // Past the deadline at the first look (a step begun late, catching
          // up) with the loop on the receive thread: that thread has taken in
          // nothing since it began running the loop. One short wait lets it
          // deliver what the host has already received. Not again once such
          // a wait found nothing, until a step is on time: a sample that is
          // not coming (a step its producer skipped) would cost every late
          // step the wait, and the process would never catch up.
          if (waited || late_wait_expired_ || !impl_.on_middleware_thread()) {
            if (extended) late_wait_expired_ = true;
            break;
          }
          deadline = now + kReceivedDeliveryWait;
          extended = true;
        }
        impl_.wait_until(*reader_, deadline);
        waited = true;
      }
    }
    auto it = cache_.upper_bound(step);  // first entry after `step`
    if (it == cache_.begin()) return nullptr;
    return std::prev(it)->second.get();
  }

  RunOutcome failure() const override { return failure_; }

 private:
  const void* find(int64_t step) const {
    auto it = cache_.find(step);
    return it == cache_.end() ? nullptr : it->second.get();
  }

  void store(int64_t step, OwnedSample sample) {
    cache_.insert_or_assign(step, std::move(sample));
    // In lockstep readers ask for steps k and k-1 at most `lookahead` behind
    // the newest. In real time, after a stall, a reader can be far behind a
    // producer that ran ahead on missed inputs; the samples it asks for must
    // still be here, or it gets its initial value (the plant: zero torque).
    const int64_t lockstep_keep = 2 * impl_.settings.lookahead + 4;
    // In real time as many as the middleware keeps (middleware.h, kRealtimeDataHistory).
    const int64_t keep = impl_.plan.realtime ? std::max<int64_t>(lockstep_keep, kRealtimeDataHistory) : lockstep_keep;
    while (!cache_.empty() && cache_.begin()->first < step - keep) cache_.erase(cache_.begin());
  }

  void take_all() {
    while (reader_->take(const_cast<void*>(scratch_.get()))) {
      const void* sample = scratch_.get();
      if (!impl_.valid_header(type_.header(sample), topic_)) continue;
      const std::string bad = type_.first_non_finite(sample);
      const int64_t step = type_.header(sample).step();
      if (!bad.empty()) {
        impl_.reject(fmt::format("topic '{}': step {} has a non-finite field '{}'", topic_, step, bad));
        continue;
      }
      if (cache_.count(step) != 0) continue;  // duplicates are dropped
      store(step, std::move(scratch_));
      scratch_ = OwnedSample(type_, type_.create());
    }
  }

  DdsTransport::Impl& impl_;
  const TopicType& type_;
  std::string topic_;
  MiddlewareWriter* writer_;  // owned by the transport's endpoints
  MiddlewareReader* reader_;
  std::string producer_;
  std::string producer_process_;
  std::map<int64_t, OwnedSample> cache_;
  bool late_wait_expired_ = false;  // a late step's wait found nothing; none again until a step is on time
  OwnedSample scratch_;
  RunOutcome failure_;
};

}  // namespace

// ---------------------------------------------------------------------------
DdsTransport::DdsTransport(const DdsSettings& settings, const ProcessPlan& plan)
    : impl_(std::make_unique<Impl>(settings, plan)) {
  Impl& m = *impl_;
  const DdsSettings& s = settings;
  if (s.step_on_receive && loop_fibers_supported()) m.fiber = std::make_unique<LoopFiber>();
  m.middleware = create_middleware(s, plan);
  m.batches_writes = m.middleware->batches_writes();

  // Progress is state, not a stream: the newest sample of each peer is what
  // counts, and a peer that matches late must still get it (transient local).
  const TopicType& progress = topic_type<msg::StepProgress>();
  m.progress_writer = m.middleware->create_writer("progress", progress, TopicKind::kProgress);
  m.progress_reader = m.watched(m.middleware->create_reader("progress", progress, TopicKind::kProgress));
  for (const ProcessPeer& peer : plan.peers) m.peer_states[peer.process] = {};
  if (!plan.realtime) {  // a paced process waits for no one and reports no steps
    if (plan.reports_progress)
      m.steps_writer = m.middleware->create_writer(steps_topic(plan.self), progress, TopicKind::kProgress);
    for (const std::string& peer : plan.lookahead_peers)
      m.steps_readers[peer] = m.watched(m.middleware->create_reader(steps_topic(peer), progress, TopicKind::kProgress));
  }

  for (const TopicRoute& r : plan.routes) {
    Impl::Endpoint e;
    e.topic = r.topic;
    e.expected_readers = r.remote_readers;
    e.outside_readers =
        r.local_producer ? static_cast<int>(std::count(s.wait_for_readers.begin(), s.wait_for_readers.end(), r.topic))
                         : 0;
    e.producer = r.producer;
    // A writer for every topic read in another process, or by a tool outside the run.
    const bool publish = r.local_producer && (!r.remote_readers.empty() || e.outside_readers > 0);
    if (publish) e.writer = m.middleware->create_writer(r.topic, *r.type, TopicKind::kData);
    if (!r.local_producer) e.reader = m.watched(m.middleware->create_reader(r.topic, *r.type, TopicKind::kData));
    m.channels[r.topic] = std::make_shared<DdsChannel>(m, *r.type, r.topic, e.writer.get(), e.reader.get(),
                                                       r.local_producer ? plan.self : r.producer,
                                                       r.local_producer ? plan.self : r.producer_process);
    m.endpoints.push_back(std::move(e));
  }
}

DdsTransport::~DdsTransport() {
  // Channels hold the endpoints' writers and readers; the middleware outlives both.
  impl_->channels.clear();
  impl_->endpoints.clear();
  impl_->steps_readers.clear();
  impl_->steps_writer.reset();
  impl_->progress_reader.reset();
  impl_->progress_writer.reset();
}

std::shared_ptr<Channel> DdsTransport::open_channel(const std::string& topic, const TopicType& type) {
  auto it = impl_->channels.find(topic);
  if (it == impl_->channels.end())
    throw std::logic_error("DdsTransport: topic '" + topic + "' is not in this process's plan");
  if (!it->second->type().same_as(type))
    throw std::logic_error(fmt::format("DdsTransport: topic '{}' is planned as {}, opened as {}", topic,
                                       it->second->type().name(), type.name()));
  return it->second;
}

RunOutcome DdsTransport::connect() {
  Impl& m = *impl_;
  const auto deadline = Clock::now() + std::chrono::duration<double>(m.settings.match_timeout);
  auto last_ready = Clock::now() - std::chrono::seconds(1);
  bool announced = false;
  bool has_outside_readers = false;
  for (const Impl::Endpoint& e : m.endpoints) has_outside_readers |= e.outside_readers > 0;
  Clock::time_point outside_matched_at{};
  for (;;) {
    std::vector<std::string> missing;
    for (const Impl::Endpoint& e : m.endpoints) {
      if (e.writer != nullptr) {
        const int matched = e.writer->matched_readers();
        const int expected = static_cast<int>(e.expected_readers.size()) + e.outside_readers;
        if (matched < expected)
          missing.push_back(fmt::format(
              "topic '{}': {} of {} readers ({}{})", e.topic, matched, expected, fmt::join(e.expected_readers, ", "),
              e.outside_readers > 0 ? fmt::format("{}{} outside the run: dds.wait_for_readers",
                                                  e.expected_readers.empty() ? "" : ", ", e.outside_readers)
                                    : ""));
      }
      if (e.reader != nullptr) {
        if (e.reader->matched_writers().current < 1)
          missing.push_back(fmt::format("topic '{}': no writer ({})", e.topic, e.producer));
      }
    }
    for (const auto& [peer, reader] : m.steps_readers)
      if (reader->matched_writers().current < 1)
        missing.push_back(fmt::format("topic '{}': no writer ({})", steps_topic(peer), peer));
    // A reader outside the run can match our writer before it has discovered
    // the writer itself, and then drops what arrives meanwhile (a Cyclone
    // reader lost the first steps so). So once every reader is matched, the
    // barrier holds a settle time before this process is ready.
    bool matched = missing.empty();
    if (matched && has_outside_readers) {
      if (outside_matched_at == Clock::time_point{}) outside_matched_at = Clock::now();
      matched = Clock::now() - outside_matched_at >= kOutsideSettle;
    } else if (!matched) {
      outside_matched_at = {};
    }
    if (matched && (!announced || Clock::now() - last_ready > std::chrono::milliseconds(200))) {
      m.publish_progress(-1, kRunning, "ready");  // repeated: a peer may match our writer late
      announced = true;
      last_ready = Clock::now();
    }
    m.poll_progress();
    // A peer that failed after completing steps leaves those steps to us (the
    // run loop stops at its failure); one that failed before step 0 ends the run.
    if (m.first_failed_step() <= 0) {
      RunOutcome o = m.peer_failed(-1);
      o.message = "before step 0: " + m.peer_failure;
      return o;
    }
    if (m.stop_requested())
      return RunOutcome::failure(FailureKind::kInterrupted, -1, m.plan.self,
                                 "before step 0: interrupted (stop requested)");
    std::vector<std::string> not_ready;
    for (const auto& [name, st] : m.peer_states)
      if (st.step < -1 && st.state == kRunning) not_ready.push_back(name);
    if (matched && not_ready.empty()) return {};
    if (Clock::now() >= deadline) {
      std::string what;
      if (!not_ready.empty()) what += fmt::format("components not ready: {}", fmt::join(not_ready, ", "));
      if (!missing.empty()) what += fmt::format("{}unmatched: {}", what.empty() ? "" : "; ", fmt::join(missing, "; "));
      return RunOutcome::failure(FailureKind::kStartup, -1, m.plan.self,
                                 fmt::format("'{}' waited {} s for its peers on DDS domain {}: {}", m.plan.self,
                                             m.settings.match_timeout, m.settings.domain_id, what));
    }
    m.progress_reader->wait(0.02);
  }
}

bool DdsTransport::before_step(int64_t step, RunOutcome& failure) {
  Impl& m = *impl_;
  if (m.plan.realtime) {  // paced: never wait for peers, keep going when one fails
    m.poll_progress();
    if (m.stop_requested()) {
      failure = RunOutcome::failure(FailureKind::kInterrupted, step, m.plan.self, "interrupted (stop requested)");
      return false;
    }
    return true;
  }
  const int64_t need = step - m.settings.lookahead;
  const auto deadline = Clock::now() + std::chrono::duration<double>(m.settings.input_timeout);
  for (;;) {
    m.poll_progress();
    if (step >= m.first_failed_step()) {  // the run's results end before this step
      failure = m.peer_failed(step);
      return false;
    }
    if (m.stop_requested()) {
      failure = RunOutcome::failure(FailureKind::kInterrupted, step, m.plan.self, "interrupted (stop requested)");
      return false;
    }
    std::string behind;  // of the peers whose progress bounds ours (the others: our inputs do)
    for (const std::string& name : m.plan.lookahead_peers) {
      const Impl::PeerState& st = m.peer_states[name];
      if (st.step < need && st.state == kRunning) {
        behind = name;
        break;
      }
    }
    if (behind.empty()) return true;
    if (Clock::now() >= deadline) {
      failure = RunOutcome::failure(FailureKind::kPeerStalled, step, m.plan.self,
                                    fmt::format("peer '{}' made no progress past step {} for {} s", behind,
                                                m.peer_states[behind].step, m.settings.input_timeout),
                                    behind);
      return false;
    }
    m.wait_until(*m.steps_readers.at(behind), Clock::now() + std::chrono::milliseconds(50));
  }
}

// Progress every lookahead/2 steps: a peer's known step lags by less than
// half the lookahead, so the lookahead wait never waits for a report that
// only comes after this process's next sample. More often costs every peer
// a wake-up per report (docs/benchmarks/distributed-experiments.md, "fewer step reports").
// Only a process that some peer waits for reports (launch/lookahead_gates.h),
// and only in lockstep: a paced process waits for no one, and its peers learn
// of its end or failure from its last report (finish) or its lost participant.
void DdsTransport::after_step(int64_t step) {
  if (!impl_->plan.reports_progress || impl_->plan.realtime) return;
  const int64_t every = std::max<int64_t>(1, impl_->settings.lookahead / 2);
  if (step % every == 0) impl_->publish_step(step);
}

RunOutcome DdsTransport::drive(const std::function<RunOutcome()>& loop) {
  return impl_->fiber != nullptr ? impl_->fiber->run(loop) : loop();
}

void DdsTransport::set_loop_thread_setup(std::function<void()> setup) {
  if (impl_->fiber != nullptr) impl_->fiber->set_thread_setup(std::move(setup));
}

void DdsTransport::sleep_until(SteadyClock::time_point t) {
  impl_->flush_writes();
  if (impl_->in_fiber())
    impl_->fiber->sleep_until(t);
  else
    std::this_thread::sleep_until(t);
}

void DdsTransport::finish(const RunOutcome& outcome) {
  Impl& m = *impl_;
  const uint8_t state = outcome.code == RunOutcome::Code::kCompleted  ? kCompleted
                        : outcome.code == RunOutcome::Code::kDiverged ? kDiverged
                                                                      : kFailed;
  m.flush_writes();  // the data first: a peer that reads our end may stop waiting for it
  m.publish_progress(outcome.steps_completed - 1, state, outcome.message);
  // Drain: every reader must have what we wrote (the recorder needs the last
  // step). One deadline for all writers; a dead reader is unmatched after the lease.
  const auto deadline = Clock::now() + std::chrono::duration<double>(m.settings.input_timeout);
  for (const Impl::Endpoint& e : m.endpoints)
    if (e.writer != nullptr) e.writer->wait_for_acknowledgments(seconds_until(deadline));
  m.progress_writer->wait_for_acknowledgments(seconds_until(deadline));
}

TransportStats DdsTransport::stats() const {
  TransportStats s;
  s.rejected_samples = impl_->rejected;
  s.foreign_samples_discarded = impl_->middleware->foreign_samples_discarded();
  s.first_rejection = impl_->first_rejection;
  s.peer_failure = impl_->peer_failure;
  s.middleware = impl_->middleware->name();
  if (impl_->fiber != nullptr) {
    const LoopFiber::Resumes r = impl_->fiber->resumes();
    s.loop_resumes_on_receive = r.by_middleware;
    s.loop_resumes_on_loop_thread = r.by_driver;
    s.loop_thread_rearmed = r.driver_rearmed;
    s.loop_thread_idle_wakeups = r.driver_idle_wakeups;
    s.loop_receive_threads = r.middleware_threads;
    s.loop_scheduled_receive_threads = r.setup_threads;
  }
  for (const Impl::Endpoint& e : impl_->endpoints) {
    if (e.writer == nullptr) continue;
    const MiddlewareWriter::Throttling t = e.writer->throttling();
    if (t.writes < 0) continue;
    s.writes_throttled = std::max<int64_t>(s.writes_throttled, 0) + t.writes;
    s.seconds_throttled += t.seconds;
  }
  if (impl_->batches_writes) {
    s.batched_samples = impl_->batched_samples;
    s.batch_sends = impl_->batch_sends;
  }
  return s;
}

void remove_shared_memory_ports(int64_t domain_id) {
  // Fast DDS names a shared-memory port after its port number (dds/rtps_ports.h).
  const int64_t first = rtps_first_port(domain_id), last = first + kRtpsPortsPerDomain;
  std::error_code ec;
  if (!std::filesystem::exists("/dev/shm", ec)) return;
  for (const auto& entry : std::filesystem::directory_iterator("/dev/shm", ec)) {
    const std::string name = entry.path().filename().string();
    long port = -1;
    for (const char* prefix : {"fastrtps_port", "sem.fastrtps_port"}) {
      const std::string p = prefix;
      if (name.rfind(p, 0) == 0) port = std::strtol(name.c_str() + p.size(), nullptr, 10);
    }
    if (port >= first && port < last) std::filesystem::remove(entry.path(), ec);
  }
}

namespace {

using SystemClock = std::chrono::system_clock;

int64_t system_ns_now() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(SystemClock::now().time_since_epoch()).count();
}

// This boot of this machine's kernel: processes that share it share CLOCK_MONOTONIC.
std::string boot_id() {
  const std::optional<std::string> text = read_text_file("/proc/sys/kernel/random/boot_id");
  if (!text) return "";
  std::string id = *text;
  while (!id.empty() && std::isspace(static_cast<unsigned char>(id.back()))) id.pop_back();
  return id;
}

// A system-clock instant on this process's steady clock. The two clocks are
// read one after the other: of a few tries the pair read closest together,
// its steady reading taken halfway, so a preemption between the two reads
// does not move the result.
Clock::time_point system_to_steady(int64_t system_ns) {
  Clock::time_point best_steady{};
  int64_t best_system = 0;
  Clock::duration best_gap = Clock::duration::max();
  for (int i = 0; i < 8; ++i) {
    const Clock::time_point before = Clock::now();
    const int64_t sys = system_ns_now();
    const Clock::time_point after = Clock::now();
    if (after - before < best_gap) {
      best_gap = after - before;
      best_steady = before + (after - before) / 2;
      best_system = sys;
    }
  }
  return best_steady + std::chrono::nanoseconds(system_ns - best_system);
}

// "start SYSTEM_NS MONOTONIC_NS BOOT_ID": the release of step 0 on the
// system clock (for other hosts, which need synchronised clocks) and on
// the proposer's CLOCK_MONOTONIC (for the processes of its host, exactly).
std::string start_message(int64_t system_ns, Clock::time_point steady, const std::string& boot) {
  return fmt::format("start {} {} {}", system_ns, steady_ns(steady), boot);
}

Clock::time_point start_of(const std::string& message, const std::string& our_boot) {
  std::istringstream in(message.substr(6));
  int64_t system_ns = 0, monotonic_ns = 0;
  std::string boot;
  in >> system_ns >> monotonic_ns >> boot;
  if (!our_boot.empty() && boot == our_boot) return Clock::time_point(std::chrono::nanoseconds(monotonic_ns));
  return system_to_steady(system_ns);
}

}  // namespace

SteadyClock::time_point DdsTransport::agree_start_time(double delay_s) {
  Impl& m = *impl_;
  const std::string our_boot = boot_id();
  // The process of the lowest index proposes (after-run processes are not peers).
  std::string proposer;
  int proposer_index = m.plan.index;
  for (const ProcessPeer& p : m.plan.peers)
    if (p.index < proposer_index) {
      proposer_index = p.index;
      proposer = p.process;
    }
  if (proposer.empty()) {
    const auto delay = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(delay_s));
    const Clock::time_point start = Clock::now() + delay;
    const int64_t start_system = system_ns_now() + std::chrono::duration_cast<std::chrono::nanoseconds>(delay).count();
    m.publish_progress(-1, kRunning, start_message(start_system, start, our_boot));
    return start;
  }
  const auto deadline = Clock::now() + std::chrono::duration<double>(m.settings.match_timeout);
  for (;;) {
    m.poll_progress();
    const std::string& msg = m.peer_states[proposer].message;
    if (msg.rfind("start ", 0) == 0) return start_of(msg, our_boot);
    if (m.stop_requested()) throw std::runtime_error("before step 0: interrupted (stop requested)");
    if (Clock::now() > deadline)
      throw std::runtime_error(fmt::format("no start time from '{}' within {} s", proposer, m.settings.match_timeout));
    m.progress_reader->wait(0.01);
  }
}

void clean_up_after_run(const DdsSettings& s, const std::vector<std::string>& processes, bool whole_run) {
  // Only Fast DDS leaves shared memory behind (Cyclone DDS runs over UDP
  // here); a run without it need not start the `fastdds` tool (a Python
  // script, a third of a second).
  if (std::none_of(processes.begin(), processes.end(),
                   [&s](const std::string& p) { return s.implementation_of(p) == "fastdds"; }))
    return;
  // Shared-memory segments of killed processes stay behind otherwise
  // (`fastdds shm clean` removes only segments no living process holds).
  if (std::system("fastdds shm clean > /dev/null 2>&1") != 0) spdlog::warn("'fastdds shm clean' failed");
  if (whole_run) remove_shared_memory_ports(s.domain_id);  // nothing of the run is in use any more
}

}  // namespace sbw
