#pragma once
// The closed set of topic types (generated from idl/sbw_topics.idl) and what
// the runtime needs to know about each: a kind tag for type-erased transports,
// the field list (names for the recording, values for finiteness checks).

#include <array>
#include <cmath>
#include <cstdint>
#include <string>

#include "sbw/msg/sbw_topics.h"

namespace sbw {

enum class TopicKind { kReference, kPlantState, kMeasurement, kStateEstimate, kActuatorCommand, kActuation };

const char* topic_kind_name(TopicKind kind);

template <class T>
struct TopicTraits;

#define SBW_TOPIC_TRAITS(Type, Kind)                     \
  template <>                                            \
  struct TopicTraits<msg::Type> {                        \
    static constexpr TopicKind kind = TopicKind::Kind;   \
    static constexpr const char* type_name = #Type;      \
  };
SBW_TOPIC_TRAITS(Reference, kReference)
SBW_TOPIC_TRAITS(PlantState, kPlantState)
SBW_TOPIC_TRAITS(Measurement, kMeasurement)
SBW_TOPIC_TRAITS(StateEstimate, kStateEstimate)
SBW_TOPIC_TRAITS(ActuatorCommand, kActuatorCommand)
SBW_TOPIC_TRAITS(Actuation, kActuation)
#undef SBW_TOPIC_TRAITS

// Calls f(kind-typed default sample) for the type behind `kind`: the bridge
// from a runtime tag back to a static type.
template <class F>
decltype(auto) dispatch_topic(TopicKind kind, F&& f) {
  switch (kind) {
    case TopicKind::kReference: return f(msg::Reference{});
    case TopicKind::kPlantState: return f(msg::PlantState{});
    case TopicKind::kMeasurement: return f(msg::Measurement{});
    case TopicKind::kStateEstimate: return f(msg::StateEstimate{});
    case TopicKind::kActuatorCommand: return f(msg::ActuatorCommand{});
    case TopicKind::kActuation: break;
  }
  return f(msg::Actuation{});
}

// visit_fields(sample, f) calls f(name, index, value) for every payload field
// (not the header), in a fixed order: index 0 for a scalar, 1..n for the
// entries of an array. field_name() joins them into a column name (x_hat_1).
// Names are unique across all topic types, so a recording can hold them all.
template <class F, std::size_t N>
void visit_array(const char* name, const std::array<double, N>& a, F& f) {
  for (std::size_t i = 0; i < N; ++i) f(name, static_cast<int>(i + 1), a[i]);
}

inline std::string field_name(const char* name, int index) {
  return index == 0 ? std::string(name) : std::string(name) + "_" + std::to_string(index);
}

template <class F>
void visit_fields(const msg::Reference& s, F&& f) {
  f("y_d", 0, s.y_d());
  f("y_d_dot", 0, s.y_d_dot());
  f("y_d_ddot", 0, s.y_d_ddot());
  f("mu", 0, s.mu());
  f("mu_dot", 0, s.mu_dot());
  f("mu_ddot", 0, s.mu_ddot());
}
template <class F>
void visit_fields(const msg::PlantState& s, F&& f) {
  f("delta_f", 0, s.delta_f());
  f("beta", 0, s.beta());
  f("yaw_rate", 0, s.yaw_rate());
  f("delta_f_dot", 0, s.delta_f_dot());
  f("tau_motor", 0, s.tau_motor());
  f("tau_align", 0, s.tau_align());
  f("tau_friction", 0, s.tau_friction());
  f("disturbance", 0, s.disturbance());
}
template <class F>
void visit_fields(const msg::Measurement& s, F&& f) {
  f("y", 0, s.y());
}
template <class F>
void visit_fields(const msg::StateEstimate& s, F&& f) {
  visit_array("x_hat", s.x_hat(), f);
  f("e_1", 0, s.e_1());
}
template <class F>
void visit_fields(const msg::ActuatorCommand& s, F&& f) {
  f("u_m", 0, s.u_m());
  visit_array("z", s.z(), f);
  visit_array("alpha", s.alpha(), f);
  visit_array("omega", s.omega(), f);
  visit_array("omega_dot", s.omega_dot(), f);
  f("psi", 0, s.psi());
  visit_array("w_hat", s.w_hat(), f);
  f("varpi_hat", 0, s.varpi_hat());
  f("r_hat", 0, s.r_hat());
  f("funnel_violation", 0, s.funnel_violation() ? 1.0 : 0.0);
}
template <class F>
void visit_fields(const msg::Actuation& s, F&& f) {
  f("u", 0, s.u());
  f("eta", 0, s.eta());
  f("u_k", 0, s.u_k());
}

// The name of the first non-finite payload field of a sample, or "" if all are finite.
template <class T>
std::string first_non_finite_field(const T& sample) {
  // Fast path, every step: v * 0 is 0 for finite v and NaN for inf or NaN.
  double probe = 0.0;
  visit_fields(sample, [&probe](const char*, int, double v) { probe += v * 0.0; });
  if (probe == 0.0) return {};
  std::string bad;
  visit_fields(sample, [&bad](const char* name, int index, double v) {
    if (bad.empty() && !std::isfinite(v)) bad = field_name(name, index);
  });
  return bad;
}

}  // namespace sbw
