#include "campaign/campaign_file.h"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "runtime/config_file.h"
#include "deployment/deployment.h"
#include "runtime/hashing.h"

namespace sbw::campaign {
namespace {

std::string yaml_text(const YAML::Node& node) {
  YAML::Emitter out;
  out << YAML::Flow << node;
  return out.c_str();
}

// A mapping of `dotted.path: value` to overrides, each labelled with its line.
Overrides overrides_of(const YAML::Node& node, const ConfigLocation& at) {
  Overrides out;
  if (!node.IsDefined() || node.IsNull()) return out;
  if (!node.IsMap()) throw_config_error(at, "must be a mapping of deployment path to value");
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string path = it->first.as<std::string>();
    const ConfigLocation loc = at.child(path, it->second, it->first);
    Override o = Override::parse(path + "=" + yaml_text(it->second));
    o.label = fmt::format("{}:{} ({})", loc.file, loc.line, loc.path);
    out.push_back(o);
  }
  return out;
}

struct LinearOrLog {
  double from = 0, to = 0;
  int64_t count = 0;
  template <class V>
  void visit(V& v) {
    v("from", from);
    v("to", to);
    v("count", count, at_least(1));
  }
};

struct Range {
  double from = 0, to = 1;
  std::string scale = "linear";
  template <class V>
  void visit(V& v) {
    v("from", from);
    v("to", to);
    v("scale", scale, one_of({"linear", "log"}));
  }
};

Axis parse_axis(const std::string& name, const YAML::Node& node, const ConfigLocation& at) {
  if (!node.IsMap()) throw_config_error(at, "must be a mapping: {path, and one of values, linear, log, range}");
  Axis a;
  a.name = name;
  a.where = at;
  const std::set<std::string> known = {"path", "values", "linear", "log", "range"};
  int forms = 0;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string key = it->first.as<std::string>();
    if (!known.count(key))
      throw_config_error(at.child(key, it->second, it->first),
                         "unknown key (known keys here: linear, log, path, range, values)");
    forms += key != "path";
  }
  if (!node["path"].IsDefined() || !node["path"].IsScalar())
    throw_config_error(at, "missing 'path' (a deployment path)");
  a.path = node["path"].Scalar();
  if (forms != 1) throw_config_error(at, "needs exactly one of: values, linear, log, range");
  if (const YAML::Node v = node["values"]; v.IsDefined()) {
    ParamReader rv(node, at);  // (finish() not called: the other keys are read here)
    rv("values", a.values);
    if (a.values.empty()) throw_config_error(at.child("values", v), "must not be empty");
  }
  for (const char* form : {"linear", "log"}) {
    const YAML::Node n = node[form];
    if (!n.IsDefined()) continue;
    const ConfigLocation fat = at.child(form, n);
    LinearOrLog spec;
    ParamReader r(n, fat);
    spec.visit(r);
    r.finish();
    const bool log = std::string(form) == "log";
    if (log && !(spec.from > 0 && spec.to > 0)) throw_config_error(fat, "a log range needs from > 0 and to > 0");
    for (int64_t i = 0; i < spec.count; ++i) {
      const double f = spec.count == 1 ? 0.0 : static_cast<double>(i) / static_cast<double>(spec.count - 1);
      if (i == 0 || i + 1 == spec.count) {  // the ends exactly as written
        a.values.push_back(i == 0 ? spec.from : spec.to);
        continue;
      }
      a.values.push_back(log ? std::exp(std::log(spec.from) + f * (std::log(spec.to) - std::log(spec.from)))
                             : spec.from + f * (spec.to - spec.from));
    }
  }
  if (const YAML::Node n = node["range"]; n.IsDefined()) {
    const ConfigLocation rat = at.child("range", n);
    Range range;
    ParamReader r(n, rat);
    range.visit(r);
    r.finish();
    if (range.scale == "log" && !(range.from > 0 && range.to > 0))
      throw_config_error(rat, "a log range needs from > 0 and to > 0");
    a.is_range = true;
    a.from = range.from;
    a.to = range.to;
    a.log_scale = range.scale == "log";
  }
  return a;
}

// The top-level keys that are plain values.
struct TopLevel {
  std::string name = "campaign";
  std::string description;
  std::string base;
  int64_t repeat = 1;
  bool golden = true;
  CampaignSpec::Keep keep = CampaignSpec::Keep::kMetrics;
  double run_time_limit = 120;
  int64_t jobs = 0;
  std::string transport = "local";
  template <class V>
  void visit(V& v) {
    v("name", name);
    v("description", description);
    v("base", base);
    v("repeat", repeat, at_least(1));
    v("golden", golden);
    v("keep", keep);
    v("run_time_limit", run_time_limit, positive());
    v("jobs", jobs, at_least(0));
    v("transport", transport, one_of({"local", "dds"}));
  }
};

struct DdsSection {
  int64_t max_parallel = 2;
  int64_t first_domain = 60;
  template <class V>
  void visit(V& v) {
    v("max_parallel", max_parallel, at_least(1));
    v("first_domain", first_domain, at_least(0));
  }
};

struct SampledSection {
  int64_t count = 10;
  int64_t seed = 1;
  template <class V>
  void visit(V& v) {
    v("count", count, at_least(1));
    v("seed", seed, at_least(0));
  }
};

struct ReportSection {
  std::string x, y;
  template <class V>
  void visit(V& v) {
    v("x", x);
    v("y", y);
  }
};

}  // namespace

namespace {

void parse_variants(CampaignSpec& c, const YAML::Node& doc, const ConfigLocation& root) {
  const YAML::Node v = doc["variants"];
  if (!v.IsDefined() || v.IsNull()) {
    c.variants.push_back({"base", {}});
    return;
  }
  const ConfigLocation vat = root.child("variants", v);
  if (!v.IsMap() || v.size() == 0) throw_config_error(vat, "must be a mapping of variant name to overrides");
  for (auto it = v.begin(); it != v.end(); ++it) {
    const std::string name = it->first.as<std::string>();
    c.variants.push_back({name, overrides_of(it->second, vat.child(name, it->second, it->first))});
  }
}

void parse_axes(CampaignSpec& c, const YAML::Node& doc, const ConfigLocation& root) {
  const YAML::Node a = doc["axes"];
  if (!a.IsDefined() || a.IsNull()) return;
  const ConfigLocation aat = root.child("axes", a);
  if (!a.IsMap()) throw_config_error(aat, "must be a mapping of axis name to {path, values}");
  for (auto it = a.begin(); it != a.end(); ++it) {
    const std::string name = it->first.as<std::string>();
    c.axes.push_back(parse_axis(name, it->second, aat.child(name, it->second, it->first)));
  }
}

void parse_sampling(CampaignSpec& c, const YAML::Node& doc, const ConfigLocation& root) {
  const YAML::Node s = doc["sampling"];
  if (s.IsDefined() && !s.IsNull()) {
    const ConfigLocation sat = root.child("sampling", s);
    if (s.IsScalar() && s.Scalar() == "grid") {
      c.sampling = CampaignSpec::Sampling::kGrid;
    } else if (s.IsMap() && s.size() == 1 && (s["random"].IsDefined() || s["latin_hypercube"].IsDefined())) {
      const bool random = s["random"].IsDefined();
      const YAML::Node body = random ? s["random"] : s["latin_hypercube"];
      SampledSection sampled;
      ParamReader r(body, sat.child(random ? "random" : "latin_hypercube", body));
      sampled.visit(r);
      r.finish();
      c.sampling = random ? CampaignSpec::Sampling::kRandom : CampaignSpec::Sampling::kLatinHypercube;
      c.samples = sampled.count;
      c.sampling_seed = static_cast<uint64_t>(sampled.seed);
    } else {
      throw_config_error(sat, "must be grid, {random: {count, seed}} or {latin_hypercube: {count, seed}}");
    }
  }
  for (const Axis& a : c.axes)
    if (a.is_range && c.sampling == CampaignSpec::Sampling::kGrid)
      throw_config_error(a.where,
                         "a range has no grid: give values, linear or log, or sample (random, latin_hypercube)");
}

// `dds:` (how many DDS runs at a time, their domains) and `report:` (the heat map's axes).
void parse_dds_and_report(CampaignSpec& c, const YAML::Node& doc, const ConfigLocation& root) {
  DdsSection dds;
  ParamReader dr(doc["dds"], root.child("dds", doc["dds"].IsDefined() ? doc["dds"] : doc));
  dds.visit(dr);
  dr.finish();
  c.dds_max_parallel = dds.max_parallel;
  c.dds_first_domain = dds.first_domain;
  ReportSection rep;
  const ConfigLocation rat = root.child("report", doc["report"].IsDefined() ? doc["report"] : doc);
  ParamReader rr(doc["report"], rat);
  rep.visit(rr);
  rr.finish();
  auto axis_named = [&c](const std::string& n) {
    return std::any_of(c.axes.begin(), c.axes.end(), [&n](const Axis& a) { return a.name == n; });
  };
  for (const std::string* r : {&rep.x, &rep.y})
    if (!r->empty() && !axis_named(*r)) throw_config_error(rat, fmt::format("no axis '{}'", *r));
  c.report_x = !rep.x.empty() ? rep.x : (c.axes.size() > 0 ? c.axes[0].name : "");
  c.report_y = !rep.y.empty() ? rep.y : (c.axes.size() > 1 ? c.axes[1].name : "");
}

// Every path against the base deployment: each variant as it is, each axis
// at one of its values (a path it does not have is an unknown key there).
void check_paths_against_base(const CampaignSpec& c, const ComponentRegistry& registry) {
  for (const Variant& v : c.variants) {
    Overrides o = c.set;
    o.insert(o.end(), v.overrides.begin(), v.overrides.end());
    load_deployment(c.base, registry, o);
  }
  for (const Axis& a : c.axes) {
    Overrides o = c.set;
    const Overrides& first = c.variants.front().overrides;
    o.insert(o.end(), first.begin(), first.end());
    Override probe{a.path, format_double(a.is_range ? a.from : a.values.front())};
    probe.label = fmt::format("{}:{} ({}.path)", a.where.file, a.where.line, a.where.path);
    o.push_back(probe);
    load_deployment(c.base, registry, o);
  }
}

}  // namespace

CampaignSpec load_campaign(const std::string& path, const ComponentRegistry& registry) {
  CampaignSpec c;
  c.file = path;
  c.text = read_config_file(path, "campaign file");
  c.hash = fnv1a64(c.text);
  ConfigLocation root;
  root.file = path;
  YAML::Node doc = load_config_yaml(c.text, root);
  if (!doc.IsMap()) throw_config_error(root, "a campaign file must be a YAML mapping");
  TopLevel top;
  ParamReader reader(doc, root);
  top.visit(reader);
  for (const char* k : {"set", "variants", "axes", "sampling", "dds", "report"}) reader.mark_used(k);
  reader.finish();
  if (top.base.empty()) throw_config_error(root, "missing 'base' (the deployment the campaign varies)");
  c.name = top.name;
  c.description = top.description;
  c.base = (std::filesystem::path(path).parent_path() / top.base).lexically_normal().string();
  c.repeat = top.repeat;
  c.golden = top.golden;
  c.keep = top.keep;
  c.run_time_limit = top.run_time_limit;
  c.jobs = top.jobs;
  c.transport = top.transport;
  c.set = overrides_of(doc["set"], root.child("set", doc["set"]));
  parse_variants(c, doc, root);
  parse_axes(c, doc, root);
  parse_sampling(c, doc, root);
  parse_dds_and_report(c, doc, root);
  check_paths_against_base(c, registry);
  return c;
}

}  // namespace sbw::campaign
