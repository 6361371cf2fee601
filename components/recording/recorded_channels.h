#pragma once
// The channels a recorder writes as messages (MCAP) or serves (live view):
// one per recorded topic, one per delivered topic (what consumers got
// through faults), and "faults" (JSON) when the deployment has faults. In
// that order, so index i is the same channel for every writer.

#include <string>
#include <vector>

#include "runtime/fault_set.h"
#include "runtime/topic_type.h"

namespace sbw {

struct RecordedChannel {
  std::string topic;             // "measurement", "measurement.delivered", "faults"
  const TopicType* type;         // nullptr for "faults"
  std::string message_encoding;  // "cdr" | "json"
  std::string schema_name;       // the IDL type name, or "sbw.faults"
  std::string schema_encoding;   // "omgidl" | "jsonschema"
  std::string schema;            // the IDL text that defines the type, or a JSON schema
};

// Throws std::runtime_error if a type has no registered IDL text.
std::vector<RecordedChannel> recorded_channels(const std::vector<std::pair<std::string, const TopicType*>>& topics,
                                               const std::vector<std::pair<std::string, const TopicType*>>& delivered,
                                               const FaultSet* faults);

// The "faults" message of `step`: {"NAME.active": 0|1, "NAME.level": x}, into `out`.
void faults_message(const FaultSet& faults, int64_t step, std::string& out);

}  // namespace sbw
