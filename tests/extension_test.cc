// A new topic type and a new component, both in the test tree only
// (tests/extension/): the IDL struct, one SBW_TOPIC line, the component
// class and one registration - nothing under components/runtime/ or
// components/builtin/. The recorder records the new topic like any other.
#include <gtest/gtest.h>

#include <filesystem>

#include "extension/lateral_acceleration.h"
#include "test_support/deployments.h"

namespace sbw {
namespace {

ComponentRegistry registry_with_extension() {
  ComponentRegistry r = builtin_components();
  r.add<sbw_ext::LateralAccelerationComponent>("lateral_acceleration", "a_y = v_x r (test extension)");
  return r;
}

TEST(Extension, ANewTopicTypeAndComponentAreWiredAndRecorded) {
  const ComponentRegistry registry = registry_with_extension();
  const Deployment d = load_deployment(testing::repo_deployment_path("paper.yaml"), registry,
                                       {{"components.lateral.type", "lateral_acceleration"},
                                        {"components.lateral.params.v_x", "8.0"},
                                        set_duration(2.0)});
  const std::string dir = testing::make_temp_dir("extension");
  const RunReport r = run_deployment(d, registry, RunOptions{dir, {}, nullptr});
  ASSERT_TRUE(r.outcome.completed()) << r.outcome.message;
  const testing::Recording rec = testing::read_recording(dir + "/recording.csv");
  ASSERT_EQ(rec.rows.size(), 2000u);
  const std::size_t a_y = rec.column("a_y"), yaw = rec.column("yaw_rate");
  int turning = 0;
  for (const auto& row : rec.rows) {
    ASSERT_EQ(row[a_y], 8.0 * row[yaw]) << "recorded exactly as computed";
    turning += row[a_y] != 0.0;
  }
  EXPECT_GT(turning, 1900) << "the vehicle turns: the values are not all zero";
  // The loop is unchanged by an extra reader: the paper's columns are those of a run without it.
  const std::string plain = testing::make_temp_dir("extension_plain");
  run_deployment(testing::load_repo_deployment("paper.yaml", {set_duration(2.0)}), builtin_components(),
                 RunOptions{plain, {}, nullptr});
  const testing::Recording base = testing::read_recording(plain + "/recording.csv");
  for (const std::string& column : base.names) EXPECT_EQ(rec.values(column), base.values(column)) << column;
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(plain);
}

TEST(Extension, TheNewTopicTypeDescribesItself) {
  const TopicType& t = topic_type<sbw_ext::msg::LateralAcceleration>();
  EXPECT_EQ(t.name(), "LateralAcceleration");
  EXPECT_EQ(t.idl_name(), "sbw_ext::msg::LateralAcceleration");
  EXPECT_EQ(t.fields(), std::vector<std::string>{"a_y"});
  EXPECT_FALSE(t.same_as(topic_type<msg::Measurement>()));
}

}  // namespace
}  // namespace sbw
