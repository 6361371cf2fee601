#include "launch/replay.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>

#include "run/deployment_graph.h"
#include "launch/process_planner.h"
#include "launch/recorded_topics.h"
#include "run/run.h"
#include "recording/csv_writer.h"
#include "runtime/atomic_file.h"
#include "runtime/cdr_encoding.h"
#include "runtime/config.h"
#include "runtime/executor.h"

namespace sbw {
namespace {

std::size_t first_byte_difference(const char* a, std::size_t size, const std::string& b) {
  std::size_t i = 0;
  while (i < size && i < b.size() && a[i] == b[i]) ++i;
  return i;
}

// The run's resolved deployment (with the overrides), the replayed component
// alone in its process; throws ConfigError naming what is missing.
Deployment replayed_deployment(const ReplayOptions& o, const ComponentRegistry& registry, const std::string& resolved,
                               const std::string& mcap) {
  namespace fs = std::filesystem;
  if (!fs::exists(resolved))
    throw ConfigError(fmt::format("{}: no {} (not the output directory of sbw run or sbw launch)", o.run_dir,
                                  kResolvedDeploymentFile));
  if (!fs::exists(mcap))
    throw ConfigError(fmt::format(
        "{}: no recording.mcap{}; replay needs a run recorded as MCAP (--set components.recorder.params.format=mcap): "
        "a CSV row has neither the samples' headers nor the fields outside runtime/topics.h",
        o.run_dir, fs::exists(o.run_dir + "/recording.csv") ? " (the run was recorded as CSV)" : ""));
  Deployment d = load_deployment(resolved, registry, o.overrides);
  std::vector<std::string> names;
  for (ComponentSpec& c : d.components) {
    names.push_back(c.name);
    c.process = c.name;  // the replayed component alone in its process
  }
  if (std::find(names.begin(), names.end(), o.component) == names.end())
    throw ConfigError(fmt::format("--component {}: no such component in {} (components: {})", o.component, resolved,
                                  fmt::join(names, ", ")));
  return d;
}

// The steps every input of the replayed component was recorded for; throws
// ConfigError naming an input topic the recording does not hold.
int64_t steps_recorded(const Deployment& d, const ProcessAssignment& plan, const RecordedTopics& recorded,
                       const std::string& component, const std::string& mcap) {
  std::vector<std::string> recorded_topics;
  for (const auto& [topic, _] : recorded) recorded_topics.push_back(topic);
  int64_t steps = d.steps;
  for (const auto& [topic, producer] : plan.remote) {
    auto it = recorded.find(topic);
    if (it == recorded.end() || it->second.empty())
      throw ConfigError(
          fmt::format("input topic '{}' of '{}' is not in {} (it holds: {}); record it (the recorder's "
                      "topics) to replay this component",
                      topic, component, mcap, fmt::join(recorded_topics, ", ")));
    steps = std::min<int64_t>(steps, it->second.rbegin()->first + 1);
  }
  return steps;
}

// One output topic at one step: the replayed sample against the recorded
// one, bit for bit - with the header fields a replay cannot reproduce (run
// id, publication time, deployment hash) taken from the recording. Counted
// in `r`; what differs is described for `report` steps at most.
void compare_step(const TopicType& type, const void* replayed, const std::string& recorded, int64_t k, double t,
                  const std::vector<double>& mine, const std::vector<double>& theirs, bool report, ReplayTopicResult& r,
                  std::string& text) {
  Sample recorded_sample = make_sample(type);
  decode_sample(type, recorded, recorded_sample.get());
  Sample again = make_sample(type);
  type.copy(replayed, again.get());
  const msg::SampleHeader& h = type.header(recorded_sample.get());
  type.header(again.get()).run_id(h.run_id());
  type.header(again.get()).publish_time_ns(h.publish_time_ns());
  type.header(again.get()).deployment_hash(h.deployment_hash());
  std::vector<char> bytes(max_encoded_cdr_size(type));
  const std::size_t size = encode_cdr(type, again.get(), bytes.data(), bytes.size());
  ++r.compared;
  if (size == recorded.size() && std::memcmp(bytes.data(), recorded.data(), size) == 0) {
    ++r.identical;
    return;
  }
  if (r.first_difference < 0) r.first_difference = k;
  std::string fields;
  for (std::size_t i = 0; i < mine.size(); ++i) {
    if (std::memcmp(&mine[i], &theirs[i], sizeof(double)) == 0) continue;
    const double diff = std::fabs(mine[i] - theirs[i]);
    if (!(diff <= r.max_abs_difference)) {
      r.max_abs_difference = diff;
      r.max_field = type.fields()[i];
    }
    fields += fmt::format("{}{} {:.17g} -> {:.17g}", fields.empty() ? "" : ", ", type.fields()[i], theirs[i], mine[i]);
  }
  if (!report) return;
  text += fmt::format("  {} step {} (t = {:.3f} s): {}\n", r.topic, k, t,
                      fields.empty() ? fmt::format("header or a field outside runtime/topics.h (encoded bytes differ "
                                                   "from byte {} of {})",
                                                   first_byte_difference(bytes.data(), size, recorded), recorded.size())
                                     : fields);
}

// What the replay found, topic by topic, before the differences.
std::string replay_summary(const ReplayOptions& o, const std::string& mcap, const ReplayResult& result) {
  std::string head = fmt::format("replay of '{}' from {}: {} steps\n", o.component, mcap, result.steps);
  for (const ReplayTopicResult& r : result.outputs) {
    if (r.identical == r.compared)
      head += fmt::format("  {}: {} of {} steps bit-identical to the recording\n", r.topic, r.identical, r.compared);
    else
      head +=
          fmt::format("  {}: {} of {} steps differ, the first at step {}; largest |difference| {:.3g} in {}\n", r.topic,
                      r.compared - r.identical, r.compared, r.first_difference, r.max_abs_difference, r.max_field);
  }
  return head;
}

// A topic the replayed component published, and its recorded samples.
struct ReplayedOutput {
  std::string topic;
  const RecordedTopicChannel* channel;
};

// Compares the replayed outputs with the recorded ones step by step; writes
// both, side by side, to DIR/replay.csv.
void compare_outputs(const ReplayOptions& o, const Deployment& d, const std::vector<ReplayedOutput>& outputs,
                     const std::string& csv_path, ReplayResult& result) {
  std::vector<std::string> columns = {"t"};
  for (const ReplayedOutput& out : outputs) {
    result.outputs.push_back({out.topic});
    for (const std::string& f : out.channel->type().fields()) {
      columns.push_back(out.topic + "." + f);
      columns.push_back(out.topic + "." + f + ".recorded");
    }
  }
  CsvWriter csv(csv_path, fmt::format("{}", fmt::join(columns, ",")), columns.size());
  std::vector<double> row(columns.size());
  std::map<std::string, int> reported;
  for (int64_t k = 0; k < result.steps; ++k) {
    std::size_t col = 0;
    const double t = static_cast<double>(k * d.period_ns) * 1e-9;
    row[col++] = t;
    bool any = false;
    for (std::size_t i = 0; i < outputs.size(); ++i) {
      const ReplayedOutput& out = outputs[i];
      const TopicType& type = out.channel->type();
      const std::size_t n = type.fields().size();
      std::vector<double> mine(n, std::nan("")), theirs(n, std::nan(""));
      auto p = out.channel->published().find(k);
      const std::string* rec = nullptr;
      if (out.channel->recorded() != nullptr)
        if (auto r = out.channel->recorded()->find(k); r != out.channel->recorded()->end()) rec = &r->second;
      if (p != out.channel->published().end()) {
        any = true;
        type.values(p->second.get(), mine.data());
        if (rec != nullptr) {
          Sample recorded_sample = make_sample(type);
          decode_sample(type, *rec, recorded_sample.get());
          type.values(recorded_sample.get(), theirs.data());
          compare_step(type, p->second.get(), *rec, k, t, mine, theirs, reported[out.topic] < o.report_steps,
                       result.outputs[i], result.text);
          if (result.outputs[i].first_difference >= 0 && result.outputs[i].compared != result.outputs[i].identical)
            reported[out.topic] = static_cast<int>(result.outputs[i].compared - result.outputs[i].identical);
        }
      }
      for (std::size_t j = 0; j < n; ++j) {
        row[col++] = mine[j];
        row[col++] = theirs[j];
      }
    }
    if (any) csv.add_row(row.data());
  }
  // Topics compared at no step (nothing recorded for them) are not reported.
  result.outputs.erase(std::remove_if(result.outputs.begin(), result.outputs.end(),
                                      [](const ReplayTopicResult& r) { return r.compared == 0; }),
                       result.outputs.end());
  const std::string csv_error = csv.close();
  if (!csv_error.empty()) throw FileWriteError(csv_error);
}

}  // namespace

ReplayResult replay_component(const ReplayOptions& o, const ComponentRegistry& registry) {
  const std::string resolved = o.run_dir + "/" + kResolvedDeploymentFile;
  const std::string mcap = o.run_dir + "/recording.mcap";
  const Deployment d = replayed_deployment(o, registry, resolved, mcap);
  RecordedTopics recorded;
  read_recorded_topics(mcap, recorded);
  DeploymentGraph deployment_graph(d, registry, BuildOptions{"", {}, o.component});
  const ProcessAssignment plan = plan_process(d, deployment_graph.topics(), o.component);
  ReplayResult result;
  const int64_t steps = steps_recorded(d, plan, recorded, o.component, mcap);

  RecordedTransport transport(recorded, /*realtime=*/false);
  {
    RunGraph graph(deployment_graph, transport, plan.remote);
    const RunOutcome outcome = graph.executor().run(steps);
    result.steps = outcome.steps_completed;
    if (!outcome.completed())
      result.text += fmt::format("replay stopped at step {}: {}\n", outcome.step, outcome.message);
  }

  const std::string out_dir = o.out_dir.empty() ? o.run_dir + "/replay-" + o.component : o.out_dir;
  std::filesystem::create_directories(out_dir);
  std::vector<ReplayedOutput> outputs;
  for (const auto& [topic, ch] : transport.channels())
    if (!ch->published().empty() && plan.remote.count(topic) == 0) outputs.push_back({topic, ch.get()});
  result.csv_path = out_dir + "/replay.csv";
  compare_outputs(o, d, outputs, result.csv_path, result);
  result.text = replay_summary(o, mcap, result) + result.text +
                fmt::format("  replayed and recorded values: {}\n", result.csv_path);
  return result;
}

}  // namespace sbw
