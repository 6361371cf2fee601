#include "host/host_damon.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace sbw {
namespace {

// A made-up DAMON sysfs interface: kdamonds/{nr_kdamonds, 0/state, 1/state, ...}.
std::string fake_admin(const std::vector<std::string>& states) {
  const std::filesystem::path dir =
      std::filesystem::path(testing::TempDir()) /
      ("damon_" + std::to_string(states.size()) + "_" + testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "nr_kdamonds") << states.size() << "\n";
  for (std::size_t i = 0; i < states.size(); ++i) {
    std::filesystem::create_directories(dir / std::to_string(i));
    std::ofstream(dir / std::to_string(i) / "state") << states[i] << "\n";
  }
  return dir.string();
}

TEST(HostDamon, ListsTheKdamondsThatAreOnAndOnlyThose) {
  const std::string admin = fake_admin({"off", "on", "on"});
  EXPECT_EQ(running_kdamonds(admin), (std::vector<std::string>{admin + "/1/state", admin + "/2/state"}));
  const std::string warning = damon_warning(running_kdamonds(admin));
  EXPECT_NE(warning.find(admin + "/1/state, " + admin + "/2/state"), std::string::npos) << warning;
  EXPECT_NE(warning.find("echo off"), std::string::npos) << "says how to switch it off: " << warning;
}

TEST(HostDamon, NoneWhereItIsOffOrAbsent) {
  EXPECT_TRUE(running_kdamonds(fake_admin({"off"})).empty());
  EXPECT_TRUE(running_kdamonds(fake_admin({})).empty());
  EXPECT_TRUE(running_kdamonds("/nonexistent/damon/admin/kdamonds").empty()) << "no DAMON sysfs interface";
  EXPECT_EQ(damon_warning({}), "");
}

}  // namespace
}  // namespace sbw
