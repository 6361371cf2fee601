#pragma once
// dds.observers: after_run. A process on the network logs every sample it
// publishes on a topic that an after-run process reads (the recorder's,
// typically) to DIR/processes/PROCESS.outputs.mcap: the CDR bytes as on DDS,
// one uncompressed MCAP channel per topic (recording/mcap_writer.h; the
// writer's own thread writes the file). When the run is over the launcher
// runs the after-run processes on these logs (launch/recorded_topics.h), so the
// recorder costs the loop no sample on the network and no wake-up, and a
// lockstep recording is byte-identical to the live one.
//
// LoggingTransport wraps the process's transport: its channels of logged
// topics log each published sample, then hand it on; everything else is the
// wrapped transport's.

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "deployment/deployment.h"
#include "runtime/transport.h"

namespace sbw {

class McapWriter;
class CdrEncoder;

// The log file of `process` in the run's output directory.
std::string output_log_path(const std::string& out_dir, const std::string& process);

// The logs in `out_dir` of the deployment's processes (a process that died
// before its first sample has none).
std::vector<std::string> output_log_paths(const Deployment& d, const std::string& out_dir);

class LoggingTransport final : public Transport {
 public:
  // Creates the log (throws naming the file if it cannot).
  LoggingTransport(std::unique_ptr<Transport> inner, const std::string& path, const std::vector<std::string>& topics,
                   int64_t period_ns);
  ~LoggingTransport() override;

  std::string name() const override { return inner_->name(); }
  std::shared_ptr<Channel> open_channel(const std::string& topic, const TopicType& type) override;
  RunOutcome connect() override { return inner_->connect(); }
  SteadyClock::time_point agree_start_time(double delay_s) override { return inner_->agree_start_time(delay_s); }
  bool before_step(int64_t step, RunOutcome& failure) override { return inner_->before_step(step, failure); }
  void after_step(int64_t step) override { inner_->after_step(step); }
  RunOutcome drive(const std::function<RunOutcome()>& loop) override { return inner_->drive(loop); }
  void set_loop_thread_setup(std::function<void()> setup) override { inner_->set_loop_thread_setup(std::move(setup)); }
  void sleep_until(SteadyClock::time_point t) override { inner_->sleep_until(t); }
  // Closes the log once the wrapped transport has finished.
  void finish(const RunOutcome& outcome) override;
  void reset() override { inner_->reset(); }
  TransportStats stats() const override { return inner_->stats(); }

  // Logs one sample of channel `channel` (an index into the logged topics).
  void log(std::size_t channel, const TopicType& type, const void* sample);
  // "" or why the log could not be written (a full disk).
  std::string error() const { return error_; }

 private:
  std::unique_ptr<Transport> inner_;
  std::vector<std::string> topics_;
  int64_t period_ns_;
  std::unique_ptr<McapWriter> writer_;
  std::unique_ptr<CdrEncoder> encoder_;
  std::vector<uint16_t> channel_ids_;  // by index into topics_, 0 until declared
  std::map<std::string, uint16_t> schema_ids_;
  std::string error_;
};

}  // namespace sbw
