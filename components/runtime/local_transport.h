#pragma once
// In-process transport: each topic keeps its last two samples, which is all
// a sequential lockstep executor needs (same-step reads take step k, delayed
// reads take step k-1, slower producers are read at their last release).

#include <map>

#include "runtime/transport.h"

namespace sbw {

class LocalTransport final : public Transport {
 public:
  std::string name() const override { return "local"; }
  std::shared_ptr<Channel> open_channel(const std::string& topic, const TopicType& type) override;
  void reset() override;

 private:
  std::map<std::string, std::shared_ptr<Channel>> channels_;
};

}  // namespace sbw
