#include "runtime/config.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace sbw {

std::string OverrideOrigins::origin_of(const YAML::Node& node) const {
  if (!node.IsDefined()) return {};
  for (const auto& [n, origin] : nodes)
    if (n.is(node)) return origin;
  return {};
}

std::string ConfigLocation::prefix() const {
  std::string s;
  if (!origin.empty()) {
    s = origin;
  } else {
    s = file.empty() ? std::string("<config>") : file;
    if (line > 0) s += ":" + std::to_string(line);
  }
  s += ": ";
  s += path.empty() ? std::string("(top level)") : path;
  return s;
}

ConfigLocation ConfigLocation::child(const std::string& key, const YAML::Node& value) const {
  return child(key, value, value);
}

ConfigLocation ConfigLocation::child(const std::string& key, const YAML::Node& value, const YAML::Node& mark) const {
  ConfigLocation at = *this;
  at.path = path.empty() ? key : path + "." + key;
  if (mark.IsDefined()) at.line = mark.Mark().line + 1;
  // A node from an override makes everything below it an override too.
  if (overrides && at.origin.empty()) at.origin = overrides->origin_of(value);
  return at;
}

ConfigLocation ConfigLocation::item(std::size_t index, const YAML::Node& value) const {
  ConfigLocation at = *this;
  at.path += "[" + std::to_string(index) + "]";
  if (value.IsDefined()) at.line = value.Mark().line + 1;
  if (overrides && at.origin.empty()) at.origin = overrides->origin_of(value);
  return at;
}

void throw_config_error(const ConfigLocation& where, const std::string& message) {
  throw ConfigError(where.prefix() + ": " + message);
}

Check<double> positive() {
  return [](const double& x) { return x > 0 ? "" : fmt::format("must be > 0, got {}", x); };
}
Check<double> non_negative() {
  return [](const double& x) { return x >= 0 ? "" : fmt::format("must be >= 0, got {}", x); };
}
Check<double> between(double lo, double hi) {
  return [lo, hi](const double& x) {
    return (x >= lo && x <= hi) ? "" : fmt::format("must be in [{}, {}], got {}", lo, hi, x);
  };
}
Check<double> open_between(double lo, double hi) {
  return [lo, hi](const double& x) {
    return (x > lo && x < hi) ? "" : fmt::format("must be in ({}, {}), got {}", lo, hi, x);
  };
}
Check<double> above_up_to(double lo, double hi) {
  return [lo, hi](const double& x) {
    return (x > lo && x <= hi) ? "" : fmt::format("must be in ({}, {}], got {}", lo, hi, x);
  };
}
Check<int64_t> at_least(int64_t lo) {
  return [lo](const int64_t& x) { return x >= lo ? "" : fmt::format("must be >= {}, got {}", lo, x); };
}
Check<int64_t> int_between(int64_t lo, int64_t hi) {
  return [lo, hi](const int64_t& x) {
    return (x >= lo && x <= hi) ? "" : fmt::format("must be in [{}, {}], got {}", lo, hi, x);
  };
}
Check<std::string> one_of(std::vector<std::string> choices) {
  return [choices](const std::string& x) {
    for (const auto& c : choices)
      if (c == x) return std::string();
    return fmt::format("must be one of [{}], got '{}'", fmt::join(choices, ", "), x);
  };
}
Check<std::string> non_empty() {
  return [](const std::string& x) { return x.empty() ? std::string("must not be empty") : std::string(); };
}
Check<std::vector<double>> all_positive() {
  return [](const std::vector<double>& v) {
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!(v[i] > 0)) return fmt::format("entry {} must be > 0, got {}", i, v[i]);
    return std::string();
  };
}

ParamReader::ParamReader(YAML::Node map, ConfigLocation where) : where_(std::move(where)) {
  // An absent or empty section reads as an empty mapping: every default applies.
  if (!map.IsDefined() || map.IsNull()) {
    map_ = YAML::Node(YAML::NodeType::Map);
    return;
  }
  if (!map.IsMap()) throw_config_error(where_, "must be a mapping");
  map_ = map;
}

ConfigLocation ParamReader::child_location(const std::string& key, const YAML::Node& child) const {
  return where_.child(key, child);
}

void ParamReader::finish() const {
  if (!map_.IsDefined() || !map_.IsMap()) return;
  for (auto it = map_.begin(); it != map_.end(); ++it) {
    std::string key = it->first.as<std::string>();
    if (used_.count(key)) continue;
    const ConfigLocation at = where_.child(key, it->second, it->first);
    std::vector<std::string> known(used_.begin(), used_.end());
    if (known.empty()) throw_config_error(at, "unknown key (this section takes no keys)");
    throw_config_error(at, fmt::format("unknown key (known keys here: {})", fmt::join(known, ", ")));
  }
}

namespace {
bool scalar_text(const YAML::Node& n, std::string& text) {
  if (!n.IsScalar()) return false;
  text = n.Scalar();
  return true;
}
}  // namespace

void ParamReader::read_value(const YAML::Node& n, const ConfigLocation& at, double& v) {
  std::string text;
  if (!scalar_text(n, text)) throw_config_error(at, "must be a number");
  try {
    std::size_t used = 0;
    double x = std::stod(text, &used);
    if (used != text.size()) throw std::invalid_argument("trailing");
    if (!std::isfinite(x)) throw_config_error(at, "must be a finite number, got '" + text + "'");
    v = x;
  } catch (const std::logic_error&) {
    throw_config_error(at, "must be a number, got '" + text + "'");
  }
}

void ParamReader::read_value(const YAML::Node& n, const ConfigLocation& at, int64_t& v) {
  std::string text;
  if (!scalar_text(n, text)) throw_config_error(at, "must be an integer");
  try {
    std::size_t used = 0;
    long long x = std::stoll(text, &used);
    if (used != text.size()) throw std::invalid_argument("trailing");
    v = x;
  } catch (const std::out_of_range&) {
    throw_config_error(at, fmt::format("must be an integer in [{}, {}], got '{}'", std::numeric_limits<int64_t>::min(),
                                       std::numeric_limits<int64_t>::max(), text));
  } catch (const std::logic_error&) {
    throw_config_error(at, "must be an integer, got '" + text + "'");
  }
}

void ParamReader::read_value(const YAML::Node& n, const ConfigLocation& at, bool& v) {
  std::string text;
  if (!scalar_text(n, text)) throw_config_error(at, "must be true or false");
  if (text == "true")
    v = true;
  else if (text == "false")
    v = false;
  else
    throw_config_error(at, "must be true or false, got '" + text + "'");
}

void ParamReader::read_value(const YAML::Node& n, const ConfigLocation& at, std::string& v) {
  if (!n.IsScalar()) throw_config_error(at, "must be a string");
  v = n.Scalar();
}

void ParamReader::read_value(const YAML::Node& n, const ConfigLocation& at, std::vector<double>& v) {
  if (!n.IsSequence()) throw_config_error(at, "must be a list of numbers");
  v.clear();
  for (std::size_t i = 0; i < n.size(); ++i) {
    double x = 0;
    read_value(n[i], at.item(i, n[i]), x);
    v.push_back(x);
  }
}

void ParamReader::read_value(const YAML::Node& n, const ConfigLocation& at, std::vector<int64_t>& v) {
  if (!n.IsSequence()) throw_config_error(at, "must be a list of integers");
  v.clear();
  for (std::size_t i = 0; i < n.size(); ++i) {
    int64_t x = 0;
    read_value(n[i], at.item(i, n[i]), x);
    v.push_back(x);
  }
}

void ParamReader::read_value(const YAML::Node& n, const ConfigLocation& at, std::vector<std::string>& v) {
  if (!n.IsSequence()) throw_config_error(at, "must be a list of names");
  v.clear();
  for (std::size_t i = 0; i < n.size(); ++i) {
    std::string x;
    read_value(n[i], at.item(i, n[i]), x);
    v.push_back(x);
  }
}

std::string format_double(double v) {
  std::string s = fmt::format("{}", v);
  // Keep it a float in YAML even when integral (e.g. "30" -> "30.0").
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

void ParamWriter::write_value(double v) { *yaml_ << format_double(v); }

void ParamWriter::write_value(const std::vector<std::string>& v) {
  *yaml_ << YAML::Flow << YAML::BeginSeq;
  for (const std::string& x : v) *yaml_ << x;
  *yaml_ << YAML::EndSeq;
}

void ParamWriter::write_value(const std::vector<double>& v) {
  *yaml_ << YAML::Flow << YAML::BeginSeq;
  for (double x : v) *yaml_ << format_double(x);
  *yaml_ << YAML::EndSeq;
}

void ParamWriter::write_value(const std::vector<int64_t>& v) {
  *yaml_ << YAML::Flow << YAML::BeginSeq;
  for (int64_t x : v) *yaml_ << x;
  *yaml_ << YAML::EndSeq;
}

void ParamWriter::line(const std::string& value) {
  *text_ += prefix_;
  *text_ += '=';
  *text_ += value;
  *text_ += '\n';
}

void ParamWriter::write_text(double v) { line(format_double(v)); }

void ParamWriter::write_text(const std::string& v) {
  std::string escaped;  // one line per value, whatever the text
  for (char c : v) {
    if (c == '\\' || c == '\n') escaped += '\\';
    escaped += c == '\n' ? 'n' : c;
  }
  line(escaped);
}

void ParamWriter::write_text(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + format_double(v[i]);
  line(s + "]");
}

void ParamWriter::write_text(const std::vector<int64_t>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + std::to_string(v[i]);
  line(s + "]");
}

void ParamWriter::write_text(const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + v[i];
  line(s + "]");
}

}  // namespace sbw
