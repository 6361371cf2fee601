#pragma once
// What the runtime knows about a topic type, type-erased: its names, its
// payload fields (recording columns, finiteness check), how to store, copy
// and CDR-encode a sample. Every transport, the recorder and the executor
// work through this one description, so a new topic type needs only
//   1. its struct in an IDL file (compiled by fastddsgen, see cmake/FastDdsGen.cmake), and
//   2. one line: SBW_TOPIC(module, Type, field, field, ...) naming the payload
//      fields to record and check (see runtime/topics.h for the built-in ones).
// The CDR encoding is the generated code's own, so samples travel on DDS
// exactly as fastddsgen's type support would send them.

#include <fastcdr/Cdr.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "sbw/msg/sbw_topics.h"

namespace sbw {

class TopicType {
 public:
  TopicType(std::string name, std::string idl_name) : name_(std::move(name)), idl_name_(std::move(idl_name)) {}
  virtual ~TopicType() = default;
  TopicType(const TopicType&) = delete;
  TopicType& operator=(const TopicType&) = delete;

  const std::string& name() const { return name_; }          // "Measurement"
  const std::string& idl_name() const { return idl_name_; }  // "sbw::msg::Measurement": the DDS type name
  // Payload values, flattened (arrays as name_1 .. name_n), in a fixed order.
  const std::vector<std::string>& fields() const { return fields_; }
  bool same_as(const TopicType& other) const { return idl_name_ == other.idl_name_; }

  virtual void* create() const = 0;  // a default sample
  virtual void destroy(void* sample) const = 0;
  virtual void copy(const void* from, void* to) const = 0;
  virtual const msg::SampleHeader& header(const void* sample) const = 0;
  virtual msg::SampleHeader& header(void* sample) const = 0;
  // The payload values in fields() order into out[0 .. fields().size()).
  virtual void values(const void* sample, double* out) const = 0;
  // One payload value, and setting one (index into fields(); a boolean takes
  // v != 0, an integer the nearest value). Faults change fields this way.
  virtual double value(const void* sample, std::size_t field) const = 0;
  virtual void set_value(void* sample, std::size_t field, double v) const = 0;
  // copy(from, to) and set_value(to, field, v) in one.
  virtual void copy_with(const void* from, void* to, std::size_t field, double v) const = 0;
  // Where a field of type double lies in every sample (bytes from its start),
  // or -1 for a boolean or integer field: faults read and write it directly.
  virtual std::ptrdiff_t double_offset(std::size_t field) const = 0;
  // The index of a field in fields(), or -1.
  int field_index(const std::string& field) const {
    for (std::size_t i = 0; i < fields_.size(); ++i)
      if (fields_[i] == field) return static_cast<int>(i);
    return -1;
  }
  // The first payload field that is not finite, or "" if all are.
  virtual std::string first_non_finite(const void* sample) const = 0;

  virtual std::size_t max_cdr_size() const = 0;
  virtual std::size_t cdr_size(const void* sample) const = 0;
  virtual void serialize(const void* sample, eprosima::fastcdr::Cdr& cdr) const = 0;
  virtual void deserialize(eprosima::fastcdr::Cdr& cdr, void* sample) const = 0;

 protected:
  std::vector<std::string> fields_;

 private:
  std::string name_;
  std::string idl_name_;
};

// The payload field list of a topic type; specialised by SBW_TOPIC.
template <class T>
struct TopicFields;

// f(name, index, value) for one field: index 0 for a scalar, 1..n for the
// entries of an array (field_name() joins them: x_hat_1).
template <class F>
void visit_field(F& f, const char* name, double v) {
  f(name, 0, v);
}
template <class F>
void visit_field(F& f, const char* name, bool v) {
  f(name, 0, v ? 1.0 : 0.0);
}
template <class F, class I, std::enable_if_t<std::is_integral_v<I> && !std::is_same_v<I, bool>, int> = 0>
void visit_field(F& f, const char* name, I v) {
  f(name, 0, static_cast<double>(v));
}
template <class F, std::size_t N>
void visit_field(F& f, const char* name, const std::array<double, N>& a) {
  for (std::size_t i = 0; i < N; ++i) f(name, static_cast<int>(i + 1), a[i]);
}

// The same for writing: f(name, index, double& v); booleans and integers go
// through a double.
template <class F>
void visit_field_mut(F& f, const char* name, double& v) {
  f(name, 0, v);
}
template <class F>
void visit_field_mut(F& f, const char* name, bool& v) {
  double d = v ? 1.0 : 0.0;
  f(name, 0, d);
  v = d != 0.0;
}
template <class F, class I, std::enable_if_t<std::is_integral_v<I> && !std::is_same_v<I, bool>, int> = 0>
void visit_field_mut(F& f, const char* name, I& v) {
  double d = static_cast<double>(v);
  f(name, 0, d);
  v = static_cast<I>(std::llround(d));
}
template <class F, std::size_t N>
void visit_field_mut(F& f, const char* name, std::array<double, N>& a) {
  for (std::size_t i = 0; i < N; ++i) f(name, static_cast<int>(i + 1), a[i]);
}

inline std::string field_name(const char* name, int index) {
  return index == 0 ? std::string(name) : std::string(name) + "_" + std::to_string(index);
}

// The name of the first non-finite payload field of a sample, or "" if all are finite.
template <class T>
std::string first_non_finite_field(const T& sample) {
  // Fast path, every step: v * 0 is 0 for finite v and NaN for inf or NaN.
  double probe = 0.0;
  TopicFields<T>::visit(sample, [&probe](const char*, int, double v) { probe += v * 0.0; });
  if (probe == 0.0) return {};
  std::string bad;
  TopicFields<T>::visit(sample, [&bad](const char* name, int index, double v) {
    if (bad.empty() && !std::isfinite(v)) bad = field_name(name, index);
  });
  return bad;
}

template <class T>
class TypedTopicType final : public TopicType {
 public:
  TypedTopicType() : TopicType(TopicFields<T>::name, TopicFields<T>::idl_name) {
    TopicFields<T>::visit(T{}, [this](const char* n, int i, double) { fields_.push_back(field_name(n, i)); });
  }
  void* create() const override { return new T(); }
  void destroy(void* s) const override { delete static_cast<T*>(s); }
  void copy(const void* from, void* to) const override { *static_cast<T*>(to) = *static_cast<const T*>(from); }
  const msg::SampleHeader& header(const void* s) const override { return static_cast<const T*>(s)->header(); }
  msg::SampleHeader& header(void* s) const override { return static_cast<T*>(s)->header(); }
  void values(const void* s, double* out) const override {
    std::size_t i = 0;
    TopicFields<T>::visit(*static_cast<const T*>(s), [out, &i](const char*, int, double v) { out[i++] = v; });
  }
  double value(const void* s, std::size_t field) const override {
    std::size_t i = 0;
    double out = 0;
    TopicFields<T>::visit(*static_cast<const T*>(s), [&](const char*, int, double v) {
      if (i++ == field) out = v;
    });
    return out;
  }
  void set_value(void* s, std::size_t field, double value) const override {
    std::size_t i = 0;
    TopicFields<T>::visit_mut(*static_cast<T*>(s), [&](const char*, int, double& v) {
      if (i++ == field) v = value;
    });
  }
  std::ptrdiff_t double_offset(std::size_t field) const override {
    T probe{};
    std::size_t i = 0;
    std::ptrdiff_t offset = -1;
    bool is_double = true;
    // visit_mut hands doubles by reference and the others through a temporary.
    TopicFields<T>::visit_mut(probe, [&](const char*, int, double& v) {
      if (i++ != field) return;
      const char* p = reinterpret_cast<const char*>(&v);
      const char* base = reinterpret_cast<const char*>(&probe);
      is_double = p >= base && p < base + sizeof(T);
      offset = p - base;
    });
    return is_double ? offset : -1;
  }
  void copy_with(const void* from, void* to, std::size_t field, double v) const override {
    *static_cast<T*>(to) = *static_cast<const T*>(from);
    set_value(to, field, v);
  }
  std::string first_non_finite(const void* s) const override {
    return first_non_finite_field(*static_cast<const T*>(s));
  }
  std::size_t max_cdr_size() const override {
    static const std::size_t size = T::getMaxCdrSerializedSize();  // a walk over the type: asked per sample
    return size;
  }
  std::size_t cdr_size(const void* s) const override { return T::getCdrSerializedSize(*static_cast<const T*>(s)); }
  void serialize(const void* s, eprosima::fastcdr::Cdr& cdr) const override {
    static_cast<const T*>(s)->serialize(cdr);
  }
  void deserialize(eprosima::fastcdr::Cdr& cdr, void* s) const override { static_cast<T*>(s)->deserialize(cdr); }
};

// The one description of topic type T (T must have a SBW_TOPIC line).
template <class T>
const TopicType& topic_type() {
  static const TypedTopicType<T> type;
  return type;
}

}  // namespace sbw

// SBW_TOPIC(module, Type, fields...): registers the IDL struct module::Type as
// a topic type whose recorded payload fields are `fields` (scalars, bounded
// double arrays, booleans or integers). Use it at global scope.
#define SBW_DETAIL_CAT(a, b) SBW_DETAIL_CAT_(a, b)
#define SBW_DETAIL_CAT_(a, b) a##b
#define SBW_DETAIL_COUNT(...) \
  SBW_DETAIL_COUNT_(__VA_ARGS__, 24, 23, 22, 21, 20, 19, 18, 17, 16, 15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1)
#define SBW_DETAIL_COUNT_(_1, _2, _3, _4, _5, _6, _7, _8, _9, _10, _11, _12, _13, _14, _15, _16, _17, _18, _19, _20, \
                          _21, _22, _23, _24, N, ...)                                                                \
  N
#define SBW_DETAIL_F(x) ::sbw::visit_field(f, #x, s.x());
#define SBW_DETAIL_M(x) ::sbw::visit_field_mut(f, #x, s.x());
#define SBW_DETAIL_E1(x) SBW_DETAIL_F(x)
#define SBW_DETAIL_E2(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E1(__VA_ARGS__)
#define SBW_DETAIL_E3(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E2(__VA_ARGS__)
#define SBW_DETAIL_E4(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E3(__VA_ARGS__)
#define SBW_DETAIL_E5(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E4(__VA_ARGS__)
#define SBW_DETAIL_E6(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E5(__VA_ARGS__)
#define SBW_DETAIL_E7(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E6(__VA_ARGS__)
#define SBW_DETAIL_E8(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E7(__VA_ARGS__)
#define SBW_DETAIL_E9(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E8(__VA_ARGS__)
#define SBW_DETAIL_E10(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E9(__VA_ARGS__)
#define SBW_DETAIL_E11(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E10(__VA_ARGS__)
#define SBW_DETAIL_E12(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E11(__VA_ARGS__)
#define SBW_DETAIL_E13(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E12(__VA_ARGS__)
#define SBW_DETAIL_E14(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E13(__VA_ARGS__)
#define SBW_DETAIL_E15(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E14(__VA_ARGS__)
#define SBW_DETAIL_E16(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E15(__VA_ARGS__)
#define SBW_DETAIL_E17(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E16(__VA_ARGS__)
#define SBW_DETAIL_E18(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E17(__VA_ARGS__)
#define SBW_DETAIL_E19(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E18(__VA_ARGS__)
#define SBW_DETAIL_E20(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E19(__VA_ARGS__)
#define SBW_DETAIL_E21(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E20(__VA_ARGS__)
#define SBW_DETAIL_E22(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E21(__VA_ARGS__)
#define SBW_DETAIL_E23(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E22(__VA_ARGS__)
#define SBW_DETAIL_E24(x, ...) SBW_DETAIL_F(x) SBW_DETAIL_E23(__VA_ARGS__)

#define SBW_DETAIL_M1(x) SBW_DETAIL_M(x)
#define SBW_DETAIL_M2(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M1(__VA_ARGS__)
#define SBW_DETAIL_M3(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M2(__VA_ARGS__)
#define SBW_DETAIL_M4(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M3(__VA_ARGS__)
#define SBW_DETAIL_M5(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M4(__VA_ARGS__)
#define SBW_DETAIL_M6(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M5(__VA_ARGS__)
#define SBW_DETAIL_M7(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M6(__VA_ARGS__)
#define SBW_DETAIL_M8(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M7(__VA_ARGS__)
#define SBW_DETAIL_M9(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M8(__VA_ARGS__)
#define SBW_DETAIL_M10(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M9(__VA_ARGS__)
#define SBW_DETAIL_M11(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M10(__VA_ARGS__)
#define SBW_DETAIL_M12(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M11(__VA_ARGS__)
#define SBW_DETAIL_M13(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M12(__VA_ARGS__)
#define SBW_DETAIL_M14(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M13(__VA_ARGS__)
#define SBW_DETAIL_M15(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M14(__VA_ARGS__)
#define SBW_DETAIL_M16(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M15(__VA_ARGS__)
#define SBW_DETAIL_M17(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M16(__VA_ARGS__)
#define SBW_DETAIL_M18(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M17(__VA_ARGS__)
#define SBW_DETAIL_M19(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M18(__VA_ARGS__)
#define SBW_DETAIL_M20(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M19(__VA_ARGS__)
#define SBW_DETAIL_M21(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M20(__VA_ARGS__)
#define SBW_DETAIL_M22(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M21(__VA_ARGS__)
#define SBW_DETAIL_M23(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M22(__VA_ARGS__)
#define SBW_DETAIL_M24(x, ...) SBW_DETAIL_M(x) SBW_DETAIL_M23(__VA_ARGS__)

#define SBW_TOPIC(module, Type, ...)                                           \
  template <>                                                                  \
  struct sbw::TopicFields<module::Type> {                                      \
    static constexpr const char* name = #Type;                                 \
    static constexpr const char* idl_name = #module "::" #Type;                \
    template <class F>                                                         \
    static void visit(const module::Type& s, F&& f) {                          \
      SBW_DETAIL_CAT(SBW_DETAIL_E, SBW_DETAIL_COUNT(__VA_ARGS__))(__VA_ARGS__) \
    }                                                                          \
    template <class F>                                                         \
    static void visit_mut(module::Type& s, F&& f) {                            \
      SBW_DETAIL_CAT(SBW_DETAIL_M, SBW_DETAIL_COUNT(__VA_ARGS__))(__VA_ARGS__) \
    }                                                                          \
  };
