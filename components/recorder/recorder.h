#pragma once
// recorder: topics of the run, one CSV row per step, or one MCAP message per
// topic and step. Off the critical path: nothing reads its output.
//
// Ports: one same-step input per recorded topic, named after the topic.
// | port    | dir | topic   | type                 | timing |
// |---------|-----|---------|----------------------|--------|
// | <topic> | in  | <topic> | that topic's type    | same step |
//
// params.topics lists the topics to record, in column order; empty (the
// default) records every topic the deployment's components publish, in the
// order the components are declared. Columns: t, then the payload fields of
// each topic (runtime/topics.h names them); a field name that two recorded
// topics share is written TOPIC.FIELD for both. SI units, radians. Numbers are
// written in the shortest form that reads back as the same double, so the file
// is exact and byte-identical across runs of the same deployment. Formatting
// and writing happen on a background thread (CsvWriter). Without an output
// directory (benchmarks) the recorder is idle: not stepped, nothing read.
//
// format: mcap (recording/mcap_writer.h) writes each recorded topic as an MCAP
// channel of that name, schema encoding omgidl (the IDL that defines the type,
// runtime/idl_sources.h), message encoding cdr: the sample's bytes as they
// travel on DDS (runtime/cdr_encoding.h), log and publish time = t_k in ns,
// sequence = k. What consumers got through faults is channel TOPIC.delivered
// (no message for a step whose sample was dropped) and the faults' state is
// channel "faults" (JSON: {"NAME.active": 0|1, "NAME.level": x}).
//
// Live view: with BuildContext::files["live"] = "[ADDRESS:]PORT" (sbw run/launch
// --live) the same channels are served to Foxglove over its WebSocket protocol
// (recorder/live_server.h), at most one step every 20 ms of wall time.
//
// With faults (runtime/faults.h), after the topics: for each recorded topic
// that sensor or communication faults act on, what a consumer got,
// TOPIC.delivered.FIELD (every field for a communication fault, the faulted
// ones for sensor faults; all the topic's faults applied, in order, as to a
// consumer they all act on); then for every fault NAME.active (0 or 1), and
// NAME.level for a ramp.

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "recording/csv_writer.h"
#include "recorder/live_server.h"
#include "recording/mcap_writer.h"
#include "recording/recorded_channels.h"
#include "runtime/cdr_encoding.h"
#include "runtime/component.h"
#include "runtime/delivery_chain.h"
#include "runtime/fault_set.h"
#include "runtime/config.h"
#include "runtime/registry.h"

namespace sbw {

class RecorderComponent final : public Component {
 public:
  // Its inputs are the topics the others publish: built after them.
  static constexpr bool kReadsEveryTopic = true;
  struct Params {
    std::vector<std::string> topics;  // empty: all
    std::string file;                 // relative to the run's output directory; "": recording.<format>
    enum class Format { kCsv, kMcap } format = Format::kCsv;
    std::string compression = "zstd";  // mcap chunks: zstd | lz4 | none
    bool index = true;                 // mcap: message and chunk indexes (seeking by time)

    template <class V>
    void visit(V& v) {
      v("topics", topics);
      v("file", file);
      v("format", format);
      v("compression", compression);
      v("index", index);
    }
    void validate(const ConfigLocation& where) const;
  };

  RecorderComponent(std::string name, const Params& params, const BuildContext& ctx);
  ~RecorderComponent() override;
  StepStatus step(const StepContext& ctx) override;
  void reset() override;
  void start() override;  // opens the recording (and the live view)
  StepStatus finish() override;
  void write_results(RunResults& results) const override;

  // Without an output directory there is nothing to record: not stepped at all.
  bool idle() const override { return path_.empty(); }

  // The column names, "t" first.
  const std::vector<std::string>& columns() const { return columns_; }

 private:
  // What consumers of one recorded topic got, through its faults.
  struct Delivered {
    InputPortBase* input;
    std::unique_ptr<DeliveryChain> chain;
    std::vector<std::size_t> fields;  // indices into the topic's fields
  };

  Params params_;
  std::string path_;  // "" = no file (no output directory)
  std::vector<InputPortBase*> recorded_;
  std::shared_ptr<const FaultSet> faults_;
  std::vector<Delivered> delivered_;
  std::vector<std::string> columns_;
  std::vector<double> row_;
  std::unique_ptr<CsvWriter> writer_;
  // Messages: format mcap, and the live view.
  std::vector<RecordedChannel> channels() const;
  void open_mcap();
  void open_live(const std::string& endpoint);
  void emit_messages(const StepContext& ctx, const std::vector<const void*>& delivered);
  bool live_due();
  std::unique_ptr<McapWriter> mcap_;
  std::vector<uint16_t> mcap_channels_;  // by recorded_channels() index
  std::string live_endpoint_;            // "[ADDRESS:]PORT" of the live view, "" for none
  std::unique_ptr<LiveServer> live_;
  std::chrono::steady_clock::duration live_interval_ = std::chrono::milliseconds(20);
  std::chrono::steady_clock::time_point last_live_{};
  CdrEncoder encoder_;
  std::vector<const void*> delivered_samples_;
  std::string json_;
  int64_t period_ns_ = 0;
  int64_t rows_ = 0;
  bool finished_ = false;
  std::string write_error_;
};

template <>
struct EnumNames<RecorderComponent::Params::Format> {
  using F = RecorderComponent::Params::Format;
  static constexpr std::pair<F, const char*> values[] = {{F::kCsv, "csv"}, {F::kMcap, "mcap"}};
};

}  // namespace sbw
