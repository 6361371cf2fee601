#pragma once
// The one JSON form of each result struct, used for summary.json and for the
// per-process results of a distributed run (which the launcher reads back).

#include <nlohmann/json.hpp>

#include "runtime/run_outcome.h"
#include "runtime/run_results.h"
#include "runtime/timing_summary.h"

namespace sbw {

using Json = nlohmann::ordered_json;

// The outcome: outcome, stopped_by, message, steps_completed and a
// structured `failure` {kind, step, peer} (absent when completed).
void write_outcome(Json& j, const RunOutcome& o);
RunOutcome read_outcome(const Json& j);

// RunMetrics as top-level keys (max_funnel_ratio, funnel_violations, tracking_error, ...).
void write_metrics(Json& j, const RunMetrics& m);
RunMetrics read_metrics(const Json& j);

Json timing_json(const TimingSummary& t);
TimingSummary timing_from(const Json& j);

// {path, format, rows}
Json recording_json(const RecordingResult& r);
RecordingResult recording_from(const Json& j);

// Faults: {name: {kind, target, active_steps, delivery_events}}.
Json faults_json(const std::map<std::string, FaultReport>& faults);
std::map<std::string, FaultReport> faults_from(const Json& j);

// RunResults: {"metrics": {...}, "recording": {...}, "faults": {...}}, each present if known.
Json results_json(const RunResults& r);
RunResults results_from(const Json& j);

}  // namespace sbw
