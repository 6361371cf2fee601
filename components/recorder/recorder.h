#pragma once
// recorder: every topic of the loop, one CSV row per step, and the run's
// figures of merit. Off the critical path: nothing reads its output.
//
// Ports
// | port        | dir | topic       | type            | timing |
// |-------------|-----|-------------|-----------------|--------|
// | reference   | in  | reference   | Reference       | same step |
// | plant_state | in  | plant_state | PlantState      | same step |
// | measurement | in  | measurement | Measurement     | same step |
// | estimate    | in  | estimate    | StateEstimate   | same step |
// | command     | in  | command     | ActuatorCommand | same step |
// | actuation   | in  | actuation   | Actuation       | same step |
//
// Columns: t, chi_1 (= y - y_d), then every payload field of the topics in
// the order above (names from runtime/topics.h). SI units, radians. Numbers
// are written in the shortest form that reads back as the same double, so
// the file is exact and byte-identical across runs of the same deployment.
// Formatting and writing happen on a background thread (CsvWriter).

#include <array>
#include <memory>
#include <string>

#include "recorder/csv_writer.h"
#include "recorder/run_statistics.h"
#include "runtime/component.h"
#include "runtime/config.h"
#include "runtime/registry.h"

namespace sbw {

class RecorderComponent final : public Component {
 public:
  struct Params {
    std::string file = "recording.csv";  // relative to the run's output directory
    double settle_time = 10.0;           // statistics "after" this time [s]
    double rho_min = 1.0;                // funnel shape used for the statistics (eq. 12)
    double rho_max = 1.0;

    template <class V>
    void visit(V& v) {
      v("file", file);
      v("settle_time", settle_time, non_negative());
      v("rho_min", rho_min, positive());
      v("rho_max", rho_max, positive());
    }
  };

  RecorderComponent(std::string name, const Params& params, const BuildContext& ctx);
  ~RecorderComponent() override;
  StepStatus step(const StepContext& ctx) override;
  void finish() override;

  const RunStatistics& statistics() const { return stats_; }
  const std::string& path() const { return path_; }
  // "" or what went wrong writing the file (known after finish()).
  const std::string& write_error() const { return write_error_; }

 private:
  static constexpr std::size_t kMaxColumns = 96;
  std::string header() const;

  Params params_;
  std::string path_;
  std::unique_ptr<CsvWriter> writer_;
  std::array<double, kMaxColumns> row_{};
  std::size_t columns_ = 0;
  RunStatistics stats_;
  std::string write_error_;
  bool finished_ = false;

  InputPort<msg::Reference> reference_{"reference", Delay::kSameStep};
  InputPort<msg::PlantState> plant_state_{"plant_state", Delay::kSameStep};
  InputPort<msg::Measurement> measurement_{"measurement", Delay::kSameStep};
  InputPort<msg::StateEstimate> estimate_{"estimate", Delay::kSameStep};
  InputPort<msg::ActuatorCommand> command_{"command", Delay::kSameStep};
  InputPort<msg::Actuation> actuation_{"actuation", Delay::kSameStep};
};

}  // namespace sbw
