#include "campaign/run_store.h"

#include <fmt/format.h>
#include <sqlite3.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

namespace sbw::campaign {
namespace {

// The metric columns of `runs`, and where each comes from.
struct MetricColumn {
  const char* name;
  double (*get)(const RunMetrics&);
  void (*put)(RunMetrics&, double);
};

#define SBW_METRIC(column, member)                                                     \
  MetricColumn {                                                                       \
    column, [](const RunMetrics& m) { return static_cast<double>(m.member); },         \
        [](RunMetrics& m, double v) { m.member = static_cast<decltype(m.member)>(v); } \
  }
const MetricColumn kMetrics[] = {
    SBW_METRIC("max_funnel_ratio", max_funnel_ratio),
    SBW_METRIC("funnel_violations", funnel_violations),
    SBW_METRIC("first_exit_time", first_violation_time),
    SBW_METRIC("time_outside_funnel", time_outside_funnel),
    SBW_METRIC("rms_error", rms_error),
    SBW_METRIC("max_abs_error", max_abs_error),
    SBW_METRIC("rms_error_after_settle", rms_error_after),
    SBW_METRIC("max_abs_error_after_settle", max_abs_error_after),
    SBW_METRIC("iae", iae),
    SBW_METRIC("peak_abs_u_m", peak_abs_u_m),
    SBW_METRIC("control_energy", control_energy),
    SBW_METRIC("chattering", chattering),
    SBW_METRIC("observer_error_rms", observer_error_rms),
    SBW_METRIC("golden_deviation", golden_deviation),
    SBW_METRIC("metric_steps", steps),
};
#undef SBW_METRIC

std::string column_name(const std::string& axis) {
  std::string out = "axis_";
  for (char ch : axis) out += (std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_');
  return out;
}

class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s_, nullptr) != SQLITE_OK)
      throw std::runtime_error(fmt::format("sqlite: {}: {}", sqlite3_errmsg(db), sql));
  }
  ~Statement() { sqlite3_finalize(s_); }
  void bind(int i, const std::string& v) { sqlite3_bind_text(s_, i, v.c_str(), -1, SQLITE_TRANSIENT); }
  void bind(int i, int64_t v) { sqlite3_bind_int64(s_, i, v); }
  void bind(int i, double v) {
    if (std::isfinite(v))
      sqlite3_bind_double(s_, i, v);
    else
      sqlite3_bind_null(s_, i);  // JSON-like: no NaN or inf in the store
  }
  void bind_null(int i) { sqlite3_bind_null(s_, i); }
  bool step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw std::runtime_error(std::string("sqlite: ") + sqlite3_errmsg(sqlite3_db_handle(s_)));
  }
  std::string text(int i) const {
    const unsigned char* t = sqlite3_column_text(s_, i);
    return t == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(t));
  }
  int64_t integer(int i) const { return sqlite3_column_int64(s_, i); }
  double real(int i) const {
    return sqlite3_column_type(s_, i) == SQLITE_NULL ? std::nan("") : sqlite3_column_double(s_, i);
  }
  bool null(int i) const { return sqlite3_column_type(s_, i) == SQLITE_NULL; }

 private:
  sqlite3_stmt* s_ = nullptr;
};

}  // namespace

RunStore::RunStore(const std::string& path) : path_(path) {
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK)
    throw std::runtime_error(
        fmt::format("{}: cannot open the campaign database: {}", path, db_ ? sqlite3_errmsg(db_) : "out of memory"));
  sqlite3_busy_timeout(db_, 10000);
  use_wal();
}

RunStore::RunStore(const std::string& path, const CampaignSpec& c) : path_(path) {
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK)
    throw std::runtime_error(
        fmt::format("{}: cannot open the campaign database: {}", path, db_ ? sqlite3_errmsg(db_) : "out of memory"));
  sqlite3_busy_timeout(db_, 10000);
  use_wal();
  exec("PRAGMA synchronous=NORMAL");
  std::vector<std::string> axes;
  for (const Axis& a : c.axes) axes.push_back(a.name);
  create_tables(axes);
  const std::string hash = fmt::format("{:016x}", c.hash);
  const std::string stored_hash = campaign_value("hash");
  if (!stored_hash.empty() && stored_hash != hash)
    throw std::runtime_error(
        fmt::format("{}: holds another campaign ('{}', file hash {}); this is '{}' (hash {}): "
                    "use another --out directory",
                    path, campaign_value("name"), stored_hash, c.name, hash));
  if (stored_hash.empty()) {
    nlohmann::ordered_json ax = nlohmann::ordered_json::array(), va = nlohmann::ordered_json::array();
    for (const Axis& a : c.axes) ax.push_back({{"name", a.name}, {"path", a.path}, {"column", column_name(a.name)}});
    for (const Variant& v : c.variants) va.push_back(v.name);
    const std::pair<const char*, std::string> rows[] = {{"name", c.name},         {"description", c.description},
                                                        {"file", c.file},         {"hash", hash},
                                                        {"base", c.base},         {"axes", ax.dump()},
                                                        {"variants", va.dump()},  {"report_x", c.report_x},
                                                        {"report_y", c.report_y}, {"text", c.text}};
    exec("BEGIN");
    for (const auto& [k, v] : rows) {
      Statement s(db_, "INSERT INTO campaign(key, value) VALUES (?, ?)");
      s.bind(1, std::string(k));
      s.bind(2, v);
      s.step();
    }
    exec("COMMIT");
  }
}

RunStore::~RunStore() {
  if (db_ != nullptr) sqlite3_close(db_);
}

// Switching to WAL needs an exclusive lock. Two connections doing it at once
// (the campaign creating its store, a reader polling it) both hold a shared
// lock, and SQLite answers one of them BUSY at once instead of calling the
// busy handler (waiting would deadlock): the campaign failed with "database
// is locked" in a full test run. So retry, bounded.
void RunStore::use_wal() const {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  for (;;) {
    const int rc = sqlite3_exec(db_, "PRAGMA journal_mode=WAL", nullptr, nullptr, nullptr);
    if (rc == SQLITE_OK) return;
    if ((rc != SQLITE_BUSY && rc != SQLITE_LOCKED) || std::chrono::steady_clock::now() >= until) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  exec("PRAGMA journal_mode=WAL");  // throws, naming the store and the reason
}

void RunStore::exec(const std::string& sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : "error";
    sqlite3_free(err);
    throw std::runtime_error(fmt::format("{}: sqlite: {}: {}", path_, msg, sql));
  }
}

void RunStore::create_tables(const std::vector<std::string>& axes) {
  exec("CREATE TABLE IF NOT EXISTS campaign (key TEXT PRIMARY KEY, value TEXT)");
  std::string runs =
      "CREATE TABLE IF NOT EXISTS runs (scenario_hash TEXT PRIMARY KEY, run_index INTEGER, variant TEXT, "
      "golden INTEGER, repeat INTEGER, seed INTEGER";
  for (const std::string& a : axes) runs += ", " + column_name(a) + " REAL";
  runs +=
      ", run_id TEXT, verdict TEXT, outcome TEXT, failure_kind TEXT, stopped_by TEXT, message TEXT, "
      "steps_completed INTEGER";
  for (const MetricColumn& m : kMetrics) runs += std::string(", ") + m.name + " REAL";
  runs += ", wall_seconds REAL, worker INTEGER, shard TEXT, recording TEXT)";
  exec(runs);
  exec(
      "CREATE TABLE IF NOT EXISTS fault_windows (scenario_hash TEXT, fault TEXT, window INTEGER, start REAL, "
      "end REAL, rms_error REAL, max_abs_error REAL, iae REAL, max_funnel_ratio REAL, violations INTEGER, "
      "recovery_time REAL, PRIMARY KEY (scenario_hash, fault, window))");
}

std::string RunStore::campaign_value(const std::string& key) const {
  Statement table(db_, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'campaign'");
  if (!table.step()) return {};  // a new database (merge target)
  Statement s(db_, "SELECT value FROM campaign WHERE key = ?");
  s.bind(1, key);
  return s.step() ? s.text(0) : std::string();
}

std::vector<std::string> RunStore::axis_names() const {
  std::vector<std::string> out;
  const std::string axes = campaign_value("axes");
  if (axes.empty()) return out;
  for (const auto& a : nlohmann::json::parse(axes)) out.push_back(a.at("name").get<std::string>());
  return out;
}

std::set<std::string> RunStore::stored() const {
  std::set<std::string> out;
  Statement s(db_, "SELECT scenario_hash FROM runs");
  while (s.step()) out.insert(s.text(0));
  return out;
}

bool RunStore::insert(const RunRecord& r) {
  const std::vector<std::string> axes = axis_names();
  std::string cols = "scenario_hash, run_index, variant, golden, repeat, seed";
  for (const std::string& a : axes) cols += ", " + column_name(a);
  cols += ", run_id, verdict, outcome, failure_kind, stopped_by, message, steps_completed";
  for (const MetricColumn& m : kMetrics) cols += std::string(", ") + m.name;
  cols += ", wall_seconds, worker, shard, recording";
  const std::size_t n = 6 + axes.size() + 7 + std::size(kMetrics) + 4;
  std::string marks;
  for (std::size_t i = 0; i < n; ++i) marks += i ? ", ?" : "?";
  exec("BEGIN IMMEDIATE");
  try {
    Statement s(db_, "INSERT OR IGNORE INTO runs (" + cols + ") VALUES (" + marks + ")");
    int i = 1;
    s.bind(i++, r.scenario_hash);
    s.bind(i++, r.index);
    s.bind(i++, r.variant);
    s.bind(i++, int64_t{r.golden ? 1 : 0});
    s.bind(i++, r.repeat);
    s.bind(i++, r.seed);
    for (std::size_t j = 0; j < axes.size(); ++j) {
      if (j < r.point.size())
        s.bind(i++, r.point[j]);
      else
        s.bind_null(i++);
    }
    s.bind(i++, r.run_id);
    s.bind(i++, r.verdict);
    s.bind(i++, r.outcome);
    s.bind(i++, r.failure_kind);
    s.bind(i++, r.stopped_by);
    s.bind(i++, r.message);
    s.bind(i++, r.steps_completed);
    for (const MetricColumn& m : kMetrics) {
      if (r.metrics)
        s.bind(i++, m.get(*r.metrics));
      else
        s.bind_null(i++);
    }
    s.bind(i++, r.wall_seconds);
    s.bind(i++, r.worker);
    s.bind(i++, r.shard);
    s.bind(i++, r.recording);
    s.step();
    const bool fresh = sqlite3_changes(db_) > 0;
    if (fresh && r.metrics)
      for (const FaultWindowMetrics& w : r.metrics->windows) {
        Statement ws(db_, "INSERT OR IGNORE INTO fault_windows VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
        ws.bind(1, r.scenario_hash);
        ws.bind(2, w.fault);
        ws.bind(3, w.index);
        ws.bind(4, w.start);
        ws.bind(5, w.end);
        ws.bind(6, w.rms_error);
        ws.bind(7, w.max_abs_error);
        ws.bind(8, w.iae);
        ws.bind(9, w.max_funnel_ratio);
        ws.bind(10, w.violations);
        ws.bind(11, w.recovery_time);
        ws.step();
      }
    exec("COMMIT");
    return fresh;
  } catch (...) {
    exec("ROLLBACK");
    throw;
  }
}

std::vector<RunRecord> RunStore::runs() const {
  const std::vector<std::string> axes = axis_names();
  std::string cols = "scenario_hash, run_index, variant, golden, repeat, seed";
  for (const std::string& a : axes) cols += ", " + column_name(a);
  cols += ", run_id, verdict, outcome, failure_kind, stopped_by, message, steps_completed";
  for (const MetricColumn& m : kMetrics) cols += std::string(", ") + m.name;
  cols += ", wall_seconds, worker, shard, recording";
  std::vector<RunRecord> out;
  Statement s(db_, "SELECT " + cols + " FROM runs ORDER BY run_index, scenario_hash");
  while (s.step()) {
    RunRecord r;
    int i = 0;
    r.scenario_hash = s.text(i++);
    r.index = s.integer(i++);
    r.variant = s.text(i++);
    r.golden = s.integer(i++) != 0;
    r.repeat = s.integer(i++);
    r.seed = s.integer(i++);
    for (std::size_t j = 0; j < axes.size(); ++j) {
      const bool null = s.null(i);
      const double v = s.real(i++);
      if (!null) r.point.push_back(v);
    }
    r.run_id = s.text(i++);
    r.verdict = s.text(i++);
    r.outcome = s.text(i++);
    r.failure_kind = s.text(i++);
    r.stopped_by = s.text(i++);
    r.message = s.text(i++);
    r.steps_completed = s.integer(i++);
    RunMetrics m;
    bool any = false;
    for (const MetricColumn& c : kMetrics) {
      any |= !s.null(i);
      c.put(m, s.real(i++));
    }
    r.wall_seconds = s.real(i++);
    r.worker = s.integer(i++);
    r.shard = s.text(i++);
    r.recording = s.text(i++);
    if (any) {
      Statement ws(db_,
                   "SELECT fault, window, start, end, rms_error, max_abs_error, iae, max_funnel_ratio, violations, "
                   "recovery_time FROM fault_windows WHERE scenario_hash = ? ORDER BY fault, window");
      ws.bind(1, r.scenario_hash);
      while (ws.step())
        m.windows.push_back({ws.text(0), ws.integer(1), ws.real(2), ws.real(3), ws.real(4), ws.real(5), ws.real(6),
                             ws.real(7), ws.integer(8), ws.real(9)});
      r.metrics = m;
    }
    out.push_back(std::move(r));
  }
  return out;
}

void RunStore::adopt_campaign_of(const RunStore& other, const std::string& other_name) {
  const std::string mine = campaign_value("hash"), theirs = other.campaign_value("hash");
  if (theirs.empty()) throw std::runtime_error(fmt::format("{}: not a campaign database", other_name));
  if (!mine.empty()) {
    if (mine != theirs)
      throw std::runtime_error(fmt::format("{} is a shard of another campaign ('{}', hash {}), not of '{}' (hash {})",
                                           other_name, other.campaign_value("name"), theirs, campaign_value("name"),
                                           mine));
    return;
  }
  create_tables(other.axis_names());
  exec("BEGIN");
  Statement s(other.db_, "SELECT key, value FROM campaign");
  while (s.step()) {
    Statement ins(db_, "INSERT INTO campaign(key, value) VALUES (?, ?)");
    ins.bind(1, s.text(0));
    ins.bind(2, s.text(1));
    ins.step();
  }
  exec("COMMIT");
}

}  // namespace sbw::campaign
