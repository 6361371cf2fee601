#pragma once
// Helpers shared by tests and benchmarks: find the repository's deployment
// files, run a deployment, read a recording back, drive a loop step by step.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "builtin/builtin.h"
#include "run/run.h"
#include "deployment/deployment.h"
#include "runtime/executor.h"
#include "runtime/local_transport.h"

namespace sbw::testing {

// Absolute path of a file under deployment/ (SBW_SOURCE_DIR is set by CMake).
std::string repo_deployment_path(const std::string& file);
Deployment load_repo_deployment(const std::string& file, const Overrides& o = {});
Deployment parse_text(const std::string& yaml, const std::string& label = "test.yaml");
// The `--set` arguments of a command line for `overrides`.
std::vector<std::string> set_arguments(const Overrides& overrides);

// A fresh, empty directory under the system temp dir (removed by the caller).
std::string make_temp_dir(const std::string& tag);
std::string read_file(const std::string& path);

// recording.csv as columns of numbers.
struct Recording {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  const std::vector<double>& row(std::size_t i) const { return rows.at(i); }
  std::size_t column(const std::string& name) const;  // throws if absent
  std::vector<double> values(const std::string& name) const;
};
Recording read_recording(const std::string& csv_path);

// A one-process run of a repository deployment, read back from its files.
struct FinishedRun {
  std::string dir;  // a fresh temp dir; the caller removes it
  RunReport report;
  Recording recording;
  nlohmann::json summary;
};
FinishedRun run_to_files(const std::string& deployment_file, const std::string& tag, const Overrides& o = {});

// Runs a deployment's components over the local transport, one step at a time.
class SteppedLoop {
 public:
  SteppedLoop(const Deployment& d, int64_t steps_to_run);
  Component& component(const std::string& name);
  // The context of the last step that ran.
  StepContext context() const;

 private:
  LocalTransport transport_;
  std::unique_ptr<DeploymentGraph> deployment_graph_;
  std::unique_ptr<RunGraph> graph_;
  int64_t steps_;
  int64_t period_ns_;
};

}  // namespace sbw::testing
