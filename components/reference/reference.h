#pragma once
// reference: the driver's steering command y_d(t) and the prescribed
// performance bound mu(t).
//
// Ports
// | port      | dir | topic     | type      | timing |
// |-----------|-----|-----------|-----------|--------|
// | reference | out | reference | Reference | every step |
//
// Equations
//   y_d = offset + A sin(w t)  (shape "sine"; section 5: A = 0.4, w = 0.4 rad/s)
//       = offset + A cos(w t)  (shape "cosine"),  = offset (shape "constant")
//   mu(t) = (mu_0 - mu_inf) e^{-l t} + mu_inf  (eq. 12; section 5: 0.3, 0.01, 0.5)
//   y_d_dot, y_d_ddot, mu_dot, mu_ddot are the exact derivatives.

#include <string>

#include "runtime/component.h"
#include "runtime/config.h"
#include "runtime/registry.h"

namespace sbw {

class ReferenceComponent final : public Component {
 public:
  enum class Shape { kSine, kCosine, kConstant };
  struct Params {
    Shape shape = Shape::kSine;
    double amplitude = 0.4;  // [rad]
    double frequency = 0.4;  // angular frequency w [rad/s]
    double offset = 0.0;     // [rad]
    double mu_0 = 0.3;       // funnel width at t = 0 [rad]
    double mu_inf = 0.01;    // final funnel width [rad]
    double mu_rate = 0.5;    // decay rate l [1/s]

    template <class V>
    void visit(V& v) {
      v("shape", shape);
      v("amplitude", amplitude);
      v("frequency", frequency, non_negative());
      v("offset", offset);
      v("mu_0", mu_0, positive());
      v("mu_inf", mu_inf, positive());
      v("mu_rate", mu_rate, non_negative());
    }
    void validate(const ConfigLocation& where) const;
  };

  ReferenceComponent(std::string name, const Params& params, const BuildContext& ctx);
  StepStatus step(const StepContext& ctx) override;
  void reset() override {}  // a function of time only: no state

 private:
  Params params_;
  Shape shape_;
  OutputPort<msg::Reference>& out_ = declare_output<msg::Reference>("reference");
};

template <>
struct EnumNames<ReferenceComponent::Shape> {
  using S = ReferenceComponent::Shape;
  static constexpr std::pair<S, const char*> values[] = {
      {S::kSine, "sine"}, {S::kCosine, "cosine"}, {S::kConstant, "constant"}};
};

}  // namespace sbw
