#include "recording/recorded_channels.h"

#include <fmt/format.h>

#include <stdexcept>

#include "recording/csv_writer.h"
#include "runtime/idl_sources.h"

namespace sbw {

std::vector<RecordedChannel> recorded_channels(const std::vector<std::pair<std::string, const TopicType*>>& topics,
                                               const std::vector<std::pair<std::string, const TopicType*>>& delivered,
                                               const FaultSet* faults) {
  std::vector<RecordedChannel> out;
  auto add = [&out](const std::string& topic, const TopicType* type) {
    const std::string idl = idl_schema_for(type->idl_name());
    if (idl.empty()) throw std::runtime_error("recording: no IDL text is registered for " + type->idl_name());
    out.push_back({topic, type, "cdr", type->idl_name(), "omgidl", idl});
  };
  for (const auto& [topic, type] : topics) add(topic, type);
  for (const auto& [topic, type] : delivered) add(topic + ".delivered", type);
  if (faults != nullptr && !faults->faults().empty()) {
    std::string properties;
    for (const FaultInstance& f : faults->faults()) {
      properties += fmt::format("{}\"{}.active\":{{\"type\":\"number\"}}", properties.empty() ? "" : ",", f.name());
      if (f.schedule.is_ramp()) properties += fmt::format(",\"{}.level\":{{\"type\":\"number\"}}", f.name());
    }
    out.push_back({"faults", nullptr, "json", "sbw.faults", "jsonschema",
                   "{\"type\":\"object\",\"properties\":{" + properties + "}}"});
  }
  return out;
}

void faults_message(const FaultSet& faults, int64_t step, std::string& out) {
  out = "{";
  for (const FaultInstance& f : faults.faults()) {
    if (out.size() > 1) out += ',';
    // Appended piece by piece: this runs every step of a recording.
    out += '"';
    out += f.name();
    out += f.schedule.active(step) ? ".active\":1" : ".active\":0";
    if (f.schedule.is_ramp()) {
      out += ",\"";
      out += f.name();
      out += ".level\":";
      CsvWriter::append_number(out, f.schedule.level(step));
    }
  }
  out += '}';
}

}  // namespace sbw
