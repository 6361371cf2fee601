#pragma once
// sbw replay: one component of a recorded run, run again against the inputs
// the run recorded (an MCAP recording: every input sample whole, header
// included, as it travelled). Its outputs are compared with the recorded
// ones, bit for bit (the header's run id, publish time and deployment hash
// taken from the recorded sample, which a replay cannot reproduce): with the
// run's own parameters they are identical; with --set overrides (a new
// controller gain) the report shows where and by how much they differ.
//
// The component is built as a process of its own (launch/process_planner.h)
// over a RecordedTransport (launch/recorded_topics.h): every topic it reads is served from the recording
// by the step in the sample's header, every topic it publishes is captured.
// Delivery faults act in the consumer's executor, so a faulted input is
// replayed as the run's consumer saw it.

#include <cstdint>
#include <string>
#include <vector>

#include "deployment/overrides.h"
#include "runtime/registry.h"

namespace sbw {

struct ReplayOptions {
  std::string run_dir;    // holds deployment.resolved.yaml and recording.mcap
  std::string component;  // the one to replay
  Overrides overrides;    // applied to the run's resolved deployment
  std::string out_dir;    // "": RUN_DIR/replay-COMPONENT; gets replay.csv
  int report_steps = 5;   // differing steps printed per output topic
};

struct ReplayTopicResult {
  std::string topic;
  int64_t compared = 0;   // steps with a recorded and a replayed sample
  int64_t identical = 0;  // of them, bit-identical
  int64_t first_difference = -1;
  double max_abs_difference = 0;  // over every payload field and step
  std::string max_field;          // where it is largest
};

struct ReplayResult {
  int64_t steps = 0;
  std::vector<ReplayTopicResult> outputs;
  std::string text;  // the report for people, differing steps included
  std::string csv_path;
  bool identical() const {
    for (const ReplayTopicResult& r : outputs)
      if (r.identical != r.compared || r.compared == 0) return false;
    return !outputs.empty();
  }
};

// Throws ConfigError for a wrong run directory, component or recording format.
ReplayResult replay_component(const ReplayOptions& options, const ComponentRegistry& registry);

}  // namespace sbw
