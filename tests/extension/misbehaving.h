#pragma once
// Components that misbehave on purpose, for the campaign tests (test tree only):
//   crasher  aborts the process at step `at` (a bug in a component, SIGABRT)
//   hanger   blocks forever at step `at` (a deadlock; only a time limit ends it)
// Each reads nothing and publishes nothing: added to a deployment beside its loop.

#include <chrono>
#include <cstdlib>
#include <thread>

#include "runtime/component.h"
#include "runtime/config.h"
#include "runtime/registry.h"

namespace sbw_ext {

class Misbehaving final : public sbw::Component {
 public:
  struct Params {
    int64_t at = 100;
    std::string how = "crash";  // crash | hang
    template <class V>
    void visit(V& v) {
      v("at", at, sbw::at_least(0));
      v("how", how, sbw::one_of({"crash", "hang"}));
    }
  };
  Misbehaving(std::string name, const Params& p, const sbw::BuildContext&) : Component(std::move(name)), p_(p) {}
  sbw::StepStatus step(const sbw::StepContext& ctx) override {
    if (ctx.step == p_.at) {
      if (p_.how == "crash") std::abort();
      for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
    }
    return sbw::StepStatus::ok();
  }
  void reset() override {}

 private:
  Params p_;
};

}  // namespace sbw_ext
