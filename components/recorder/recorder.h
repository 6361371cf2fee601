#pragma once
// recorder: topics of the run, one CSV row per step. Off the critical path:
// nothing reads its output.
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

#include <memory>
#include <string>
#include <vector>

#include "recorder/csv_writer.h"
#include "runtime/component.h"
#include "runtime/config.h"
#include "runtime/registry.h"

namespace sbw {

class RecorderComponent final : public Component {
 public:
  struct Params {
    std::vector<std::string> topics;     // empty: all
    std::string file = "recording.csv";  // relative to the run's output directory

    template <class V>
    void visit(V& v) {
      v("topics", topics);
      v("file", file);
    }
  };

  RecorderComponent(std::string name, const Params& params, const BuildContext& ctx);
  ~RecorderComponent() override;
  StepStatus step(const StepContext& ctx) override;
  void reset() override;
  StepStatus finish() override;
  void write_results(RunResults& results) const override;

  // Without an output directory there is nothing to record: not stepped at all.
  bool idle() const override { return path_.empty(); }

  // The column names, "t" first.
  const std::vector<std::string>& columns() const { return columns_; }

 private:
  Params params_;
  std::string path_;  // "" = no file (no output directory)
  std::vector<InputPortBase*> recorded_;
  std::vector<std::string> columns_;
  std::vector<double> row_;
  std::unique_ptr<CsvWriter> writer_;
  int64_t rows_ = 0;
  bool finished_ = false;
  std::string write_error_;
};

}  // namespace sbw
