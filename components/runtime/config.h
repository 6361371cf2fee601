#pragma once
// Reading and writing component parameters from YAML with precise errors.
//
// Every parameter struct has one `template <class V> void visit(V& v)` that
// lists its fields once; ParamReader fills the struct from YAML (checking
// types, ranges and unknown keys), ParamWriter emits the resolved values.
// Errors read "FILE:LINE: key.path: message".

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace sbw {

// A configuration problem found before the run starts.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Nodes of a deployment tree that came from a command-line override
// (`--set path=value`), with the text of that override: errors in them name
// the override instead of a line of the file (deployment/overrides.h).
struct OverrideOrigins {
  std::vector<std::pair<YAML::Node, std::string>> nodes;  // node, "--set path=value"
  // The override `node` came from, or "" if it is from the file.
  std::string origin_of(const YAML::Node& node) const;
};

// Where a YAML node came from: for messages.
struct ConfigLocation {
  std::string file;
  std::string path;                                  // dotted key path, e.g. components.controller.params.c1
  int line = 0;                                      // 1-based, 0 if unknown
  std::string origin;                                // "--set path=value" when the node came from an override, else ""
  std::shared_ptr<const OverrideOrigins> overrides;  // to find the origin of child nodes

  // "file:line: path", or "--set path=value: path" for an overridden node.
  std::string prefix() const;
  // The location of `key` below this one, holding `value` (line of `value`).
  ConfigLocation child(const std::string& key, const YAML::Node& value) const;
  // The same with the line of `mark` (the mapping key of `value`).
  ConfigLocation child(const std::string& key, const YAML::Node& value, const YAML::Node& mark) const;
  // The location of entry `index` of a list below this one.
  ConfigLocation item(std::size_t index, const YAML::Node& value) const;
};

[[noreturn]] void throw_config_error(const ConfigLocation& where, const std::string& message);

// A check on a value: returns an empty string when fine, else what is wrong.
template <class T>
using Check = std::function<std::string(const T&)>;

Check<double> positive();
Check<double> non_negative();
Check<double> between(double lo, double hi);       // lo <= x <= hi
Check<double> open_between(double lo, double hi);  // lo < x < hi
Check<double> above_up_to(double lo, double hi);   // lo < x <= hi
Check<int64_t> at_least(int64_t lo);
Check<int64_t> int_between(int64_t lo, int64_t hi);  // lo <= x <= hi
Check<std::string> one_of(std::vector<std::string> choices);
Check<std::string> non_empty();
Check<std::vector<double>> all_positive();

// A parameter with a fixed set of choices is an enum, parsed once: its names
// in one table, beside the enum -
//   enum class Shape { kSine, kConstant };
//   template <> struct EnumNames<Shape> {
//     static constexpr std::pair<Shape, const char*> values[] = {{Shape::kSine, "sine"}, {Shape::kConstant,
//     "constant"}};
//   };
// - and then `v("shape", shape)` in a visit(): reading accepts the names and
// lists them in its error, writing gives the name (the resolved YAML and the
// hashes are those of the string).
template <class E>
struct EnumNames;
template <class E, class = void>
struct is_named_enum : std::false_type {};
template <class E>
struct is_named_enum<E, std::void_t<decltype(EnumNames<E>::values)>> : std::true_type {};

template <class E>
const char* name_of(E value) {
  for (const auto& [v, name] : EnumNames<E>::values)
    if (v == value) return name;
  return "?";
}

template <class T, class = void>
struct has_visit : std::false_type {};
template <class T>
struct has_visit<T, std::void_t<decltype(std::declval<T&>().template visit<int>(std::declval<int&>()))>>
    : std::true_type {};

// Fills a struct from a YAML mapping. Keys that are absent keep the struct's
// default. Call finish() once all fields are visited: unknown keys are errors.
class ParamReader {
 public:
  ParamReader(YAML::Node map, ConfigLocation where);

  template <class T>
  void operator()(const char* key, T& value, Check<T> check = {}) {
    const YAML::Node child = static_cast<const YAML::Node&>(map_)[key];
    used_.insert(key);
    if (!child.IsDefined() || child.IsNull()) return;
    ConfigLocation at = child_location(key, child);
    read_value(child, at, value);
    if (check) {
      std::string problem = check(value);
      if (!problem.empty()) throw_config_error(at, problem);
    }
  }

  // A key handled outside visit(): not unknown.
  void mark_used(const std::string& key) { used_.insert(key); }
  void finish() const;
  const ConfigLocation& where() const { return where_; }

 private:
  ConfigLocation child_location(const std::string& key, const YAML::Node& child) const;

  static void read_value(const YAML::Node& n, const ConfigLocation& at, double& v);
  static void read_value(const YAML::Node& n, const ConfigLocation& at, int64_t& v);
  static void read_value(const YAML::Node& n, const ConfigLocation& at, bool& v);
  static void read_value(const YAML::Node& n, const ConfigLocation& at, std::string& v);
  static void read_value(const YAML::Node& n, const ConfigLocation& at, std::vector<double>& v);
  static void read_value(const YAML::Node& n, const ConfigLocation& at, std::vector<int64_t>& v);
  static void read_value(const YAML::Node& n, const ConfigLocation& at, std::vector<std::string>& v);

  template <class E, std::enable_if_t<is_named_enum<E>::value, int> = 0>
  static void read_value(const YAML::Node& n, const ConfigLocation& at, E& v) {
    std::string text;
    read_value(n, at, text);
    std::vector<std::string> names;
    for (const auto& [value, name] : EnumNames<E>::values) {
      if (text == name) {
        v = value;
        return;
      }
      names.emplace_back(name);
    }
    throw_config_error(at, one_of(names)(text));
  }

  template <class S, std::enable_if_t<has_visit<S>::value, int> = 0>
  static void read_value(const YAML::Node& n, const ConfigLocation& at, S& s) {
    if (!n.IsMap()) throw_config_error(at, "must be a mapping");
    ParamReader sub(n, at);
    s.visit(sub);
    sub.finish();
  }

  template <class S, std::enable_if_t<has_visit<S>::value, int> = 0>
  static void read_value(const YAML::Node& n, const ConfigLocation& at, std::vector<S>& v) {
    if (!n.IsSequence()) throw_config_error(at, "must be a list");
    v.clear();
    for (std::size_t i = 0; i < n.size(); ++i) {
      const ConfigLocation item = at.item(i, n[i]);
      S s{};
      read_value(n[i], item, s);
      v.push_back(s);
    }
  }

  YAML::Node map_;
  ConfigLocation where_;
  std::set<std::string> used_;
};

// Emits a struct's fields in visit order: as a YAML mapping body (keys and
// values), or as canonical "path=value" lines (identity hashes: as exact as
// the YAML, and much cheaper to produce).
class ParamWriter {
 public:
  explicit ParamWriter(YAML::Emitter& out) : yaml_(&out) {}
  ParamWriter(std::string& text, std::string prefix) : text_(&text), prefix_(std::move(prefix)) {}

  template <class T>
  void operator()(const char* key, const T& value, Check<T> = {}) {
    if (yaml_ != nullptr) {
      *yaml_ << YAML::Key << key << YAML::Value;
      write_value(value);
      return;
    }
    const std::size_t saved = prefix_.size();
    if (!prefix_.empty()) prefix_ += '.';
    prefix_ += key;
    write_text(value);
    prefix_.resize(saved);
  }

 private:
  void write_value(double v);
  void write_value(int64_t v) { *yaml_ << v; }
  void write_value(bool v) { *yaml_ << v; }
  void write_value(const std::string& v) { *yaml_ << v; }
  void write_value(const std::vector<double>& v);
  void write_value(const std::vector<int64_t>& v);
  void write_value(const std::vector<std::string>& v);

  template <class E, std::enable_if_t<is_named_enum<E>::value, int> = 0>
  void write_value(E v) {
    write_value(std::string(name_of(v)));
  }
  template <class S, std::enable_if_t<has_visit<S>::value, int> = 0>
  void write_value(const S& s) {
    *yaml_ << YAML::BeginMap;
    const_cast<S&>(s).visit(*this);
    *yaml_ << YAML::EndMap;
  }
  template <class S, std::enable_if_t<has_visit<S>::value, int> = 0>
  void write_value(const std::vector<S>& v) {
    *yaml_ << YAML::BeginSeq;
    for (const S& s : v) write_value(s);
    *yaml_ << YAML::EndSeq;
  }

  void line(const std::string& value);
  void write_text(double v);
  void write_text(int64_t v) { line(std::to_string(v)); }
  void write_text(bool v) { line(v ? "true" : "false"); }
  void write_text(const std::string& v);
  void write_text(const std::vector<double>& v);
  void write_text(const std::vector<int64_t>& v);
  void write_text(const std::vector<std::string>& v);
  template <class E, std::enable_if_t<is_named_enum<E>::value, int> = 0>
  void write_text(E v) {
    write_text(std::string(name_of(v)));
  }
  template <class S, std::enable_if_t<has_visit<S>::value, int> = 0>
  void write_text(const S& s) {
    const_cast<S&>(s).visit(*this);
  }
  template <class S, std::enable_if_t<has_visit<S>::value, int> = 0>
  void write_text(const std::vector<S>& v) {
    const std::size_t saved = prefix_.size();
    for (std::size_t i = 0; i < v.size(); ++i) {
      prefix_ += "[" + std::to_string(i) + "]";
      write_text(v[i]);
      prefix_.resize(saved);
    }
    if (v.empty()) line("[]");
  }

  YAML::Emitter* yaml_ = nullptr;
  std::string* text_ = nullptr;
  std::string prefix_;
};

// Shortest text that reads back as exactly the same double.
std::string format_double(double v);

}  // namespace sbw
