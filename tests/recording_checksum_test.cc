// The recorded values of the paper scenario do not change when the runtime
// changes: tests/data/paper_recording_columns.txt holds, for every column of
// deployment/paper.yaml's recording.csv as it was before the runtime
// refactoring, the FNV-1a 64 hash of the column's text (written by
// scripts/column_checksums.py). New columns may appear; no old one may change
// or disappear. Re-baselined once, on purpose: the plant's stage cosines from
// one sin/cos pair per step (plant/cosine_near.h) moved 27 of the 66
// columns by at most 5e-13 of their range; the verdict and every summary
// figure printed to 4 digits stayed the same.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "runtime/hashing.h"
#include "test_support/deployments.h"

namespace sbw {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string field;
  while (std::getline(s, field, ',')) out.push_back(field);
  return out;
}

// Column name -> FNV-1a 64 of its fields joined by '\n' (the script's definition).
std::map<std::string, uint64_t> column_checksums(const std::string& csv_path) {
  std::ifstream in(csv_path);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> names = split(line);
  std::vector<uint64_t> h(names.size(), 0xcbf29ce484222325ULL);
  bool first = true;
  while (std::getline(in, line)) {
    const std::vector<std::string> fields = split(line);
    if (fields.size() != names.size()) throw std::runtime_error("ragged row in " + csv_path);
    for (std::size_t c = 0; c < names.size(); ++c) {
      if (!first) h[c] = fnv1a64("\n", h[c]);
      h[c] = fnv1a64(fields[c], h[c]);
    }
    first = false;
  }
  std::map<std::string, uint64_t> out;
  for (std::size_t c = 0; c < names.size(); ++c) out[names[c]] = h[c];
  return out;
}

TEST(RecordingChecksum, EveryColumnOfThePaperScenarioIsUnchanged) {
  std::ifstream expected_file(std::string(SBW_SOURCE_DIR) + "/tests/data/paper_recording_columns.txt");
  ASSERT_TRUE(expected_file.good());
  std::map<std::string, uint64_t> expected;
  std::string name, hex;
  while (expected_file >> name >> hex) expected[name] = std::stoull(hex, nullptr, 16);
  ASSERT_EQ(expected.size(), 66u) << "the committed file lists the 66 columns of before the change";

  testing::FinishedRun r = testing::run_to_files("paper.yaml", "checksum");
  const std::map<std::string, uint64_t> got = column_checksums(r.dir + "/recording.csv");
  for (const auto& [column, hash] : expected) {
    auto it = got.find(column);
    ASSERT_NE(it, got.end()) << "column " << column << " is no longer recorded";
    EXPECT_EQ(it->second, hash) << "column " << column << " changed";
  }
  std::filesystem::remove_all(r.dir);
}

}  // namespace
}  // namespace sbw
