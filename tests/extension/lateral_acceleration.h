#pragma once
// lateral_acceleration: a component and its topic type defined in the test
// tree only, to show that adding both touches nothing under
// components/runtime/ or components/builtin/ (tests/extension_test.cc).
//
// Ports
// | port         | dir | topic        | type                | timing |
// |--------------|-----|--------------|---------------------|--------|
// | plant_state  | in  | plant_state  | PlantState          | same step: yaw_rate |
// | acceleration | out | acceleration | LateralAcceleration | every step |
//
//   a_y = v_x r   (the steady-turn lateral acceleration; v_x in m/s)

#include "runtime/component.h"
#include "runtime/config.h"
#include "runtime/registry.h"
#include "sbw_ext/msg/lateral_topics.h"

// The one line that makes the IDL struct a topic type.
SBW_TOPIC(sbw_ext::msg, LateralAcceleration, a_y)

namespace sbw_ext {

class LateralAccelerationComponent final : public sbw::Component {
 public:
  struct Params {
    double v_x = 30.0 / 3.6;  // [m/s]
    template <class V>
    void visit(V& v) {
      v("v_x", v_x, sbw::positive());
    }
  };

  LateralAccelerationComponent(std::string name, const Params& params, const sbw::BuildContext&)
      : Component(std::move(name)), params_(params) {}
  sbw::StepStatus step(const sbw::StepContext&) override {
    out_.sample().a_y(params_.v_x * plant_state_.get().yaw_rate());
    return sbw::StepStatus::ok();
  }
  void reset() override {}

 private:
  Params params_;
  sbw::InputPort<sbw::msg::PlantState>& plant_state_ =
      declare_input<sbw::msg::PlantState>("plant_state", sbw::Delay::kSameStep);
  sbw::OutputPort<msg::LateralAcceleration>& out_ = declare_output<msg::LateralAcceleration>("acceleration");
};

}  // namespace sbw_ext
