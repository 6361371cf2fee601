#include "test_support/deployments.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

namespace sbw::testing {

std::string repo_deployment_path(const std::string& file) {
  return std::string(SBW_SOURCE_DIR) + "/deployment/" + file;
}

Deployment load_repo_deployment(const std::string& file, const Overrides& o) {
  return load_deployment(repo_deployment_path(file), builtin_components(), o);
}

std::vector<std::string> set_arguments(const Overrides& overrides) {
  std::vector<std::string> args;
  for (const Override& o : overrides) {
    args.push_back("--set");
    args.push_back(o.path + "=" + o.value);
  }
  return args;
}

Deployment parse_text(const std::string& yaml, const std::string& label) {
  return parse_deployment(yaml, label, builtin_components());
}

std::string make_temp_dir(const std::string& tag) {
  std::random_device rd;
  auto dir = std::filesystem::temp_directory_path() / ("sbw_test_" + tag + "_" + std::to_string(rd()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t Recording::column(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return i;
  throw std::runtime_error("recording has no column " + name);
}

std::vector<double> Recording::values(const std::string& name) const {
  std::size_t c = column(name);
  std::vector<double> v;
  v.reserve(rows.size());
  for (const auto& r : rows) v.push_back(r.at(c));
  return v;
}

Recording read_recording(const std::string& csv_path) {
  std::ifstream in(csv_path);
  if (!in) throw std::runtime_error("cannot read " + csv_path);
  Recording rec;
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(csv_path + ": empty");
  {
    std::stringstream s(line);
    std::string name;
    while (std::getline(s, name, ',')) rec.names.push_back(name);
  }
  while (std::getline(in, line)) {
    std::vector<double> row;
    row.reserve(rec.names.size());
    const char* p = line.c_str();
    while (*p) {
      char* end = nullptr;
      row.push_back(std::strtod(p, &end));
      if (end == p) throw std::runtime_error(csv_path + ": bad number in: " + line.substr(0, 80));
      p = end;
      if (*p == ',') ++p;
    }
    if (row.size() != rec.names.size())
      throw std::runtime_error(csv_path + ": row with " + std::to_string(row.size()) + " fields, header has " +
                               std::to_string(rec.names.size()));
    rec.rows.push_back(std::move(row));
  }
  return rec;
}

FinishedRun run_to_files(const std::string& deployment_file, const std::string& tag, const Overrides& o) {
  FinishedRun r;
  r.dir = make_temp_dir(tag);
  const Deployment d = load_repo_deployment(deployment_file, o);
  r.report = run_deployment(d, builtin_components(), RunOptions{r.dir, {}});
  r.recording = read_recording(r.dir + "/recording.csv");
  r.summary = nlohmann::json::parse(read_file(r.dir + "/summary.json"));
  return r;
}

SteppedLoop::SteppedLoop(const Deployment& d, int64_t steps_to_run) : steps_(steps_to_run), period_ns_(d.period_ns) {
  deployment_graph_ = std::make_unique<DeploymentGraph>(d, builtin_components());
  graph_ = std::make_unique<RunGraph>(*deployment_graph_, transport_);
  RunOutcome o = graph_->executor().run(steps_to_run);
  if (!o.completed()) throw std::runtime_error("SteppedLoop: run stopped: " + o.message);
}

Component& SteppedLoop::component(const std::string& name) {
  Component* c = graph_->executor().find(name);
  if (c == nullptr) throw std::runtime_error("no component " + name);
  return *c;
}

StepContext SteppedLoop::context() const {
  const int64_t k = steps_ - 1;
  return StepContext{k, static_cast<double>(k * period_ns_) * 1e-9, static_cast<double>(period_ns_) * 1e-9};
}

}  // namespace sbw::testing
