#pragma once
// relay: out = in + 1, for transport tests and the DDS ping-pong benchmark
// (two relays, one with a delayed input, make a 2-hop lockstep loop).
//
// Ports
// | port | dir | topic | type        | timing |
// |------|-----|-------|-------------|--------|
// | in   | in  | in    | Measurement | same step, or delayed (params.delayed) with initial 0 |
// | out  | out | out   | Measurement | every step |

#include "runtime/component.h"
#include "runtime/config.h"
#include "runtime/registry.h"

namespace sbw {

class RelayComponent final : public Component {
 public:
  struct Params {
    bool delayed = false;

    template <class V>
    void visit(V& v) {
      v("delayed", delayed);
    }
  };

  RelayComponent(std::string name, const Params& params, const BuildContext& ctx)
      : Component(std::move(name)),
        in_(declare_input<msg::Measurement>("in", params.delayed ? Delay::kDelayed : Delay::kSameStep)) {}
  StepStatus step(const StepContext&) override {
    out_.sample().y(in_.get().y() + 1.0);
    return StepStatus::ok();
  }
  void reset() override {}

 private:
  InputPort<msg::Measurement>& in_;
  OutputPort<msg::Measurement>& out_ = declare_output<msg::Measurement>("out");
};

}  // namespace sbw
