// `pendubench instances` as a user meets it: the comparison suite's 20 random targets listed with
// the angles the loader computes, as a table and as JSON; bad input refused (tests/corpus/cli/instances.txt).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <sstream>
#include <string>

#include "experiments/suite/instances.h"
#include "experiments/suite/suite.h"
#include "tests/experiments/cli/cli_run.h"

namespace {

using pendubench::testing::CliRun;
using pendubench::testing::CorpusEntry;
using pendubench::testing::Pendubench;

const std::string kComparison = std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/suites/comparison.toml";

// The comparison suite names every registered backend; a build without one cannot load it.
bool LoadComparison(pendubench::Suite* s, std::string* why) {
  try {
    *s = pendubench::LoadSuite(kComparison);
    return true;
  } catch (const std::invalid_argument& e) {
    *why = e.what();
    if (why->find("unknown optimizer") == std::string::npos) throw;
    return false;
  }
}

TEST(CliInstances, JsonListsTheComparisonsTwentyTargetsAsTheLoaderComputesThem) {
  pendubench::Suite suite;
  std::string why;
  if (!LoadComparison(&suite, &why)) GTEST_SKIP() << why;
  const CliRun r = Pendubench("instances " + kComparison + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["suite"], "comparison");
  EXPECT_EQ(j["sha256"], suite.sha256);
  const auto& list = j["instances"];
  ASSERT_EQ(list.size(), suite.instances.size());
  int targets = 0;
  for (size_t i = 0; i < list.size(); ++i) {
    const pendubench::SuiteInstance& inst = suite.instances[i];
    EXPECT_EQ(list[i]["name"], inst.problem_case.name);
    EXPECT_EQ(list[i]["group"], inst.group);
    const auto target = list[i]["target_q"].get<std::vector<double>>();
    ASSERT_EQ(target.size(), 2u);
    for (double q : target) EXPECT_TRUE(std::isfinite(q)) << list[i];
    EXPECT_EQ(target, inst.problem_case.target_q);  // exactly: JSON keeps the round-trip digits
    EXPECT_EQ(list[i]["start_q"].get<std::vector<double>>(), inst.problem_case.start_q);
    EXPECT_EQ(list[i]["sha256"], pendubench::ResolvedSha256(inst.problem_case));
    if (inst.family == "targets") {
      ++targets;
      EXPECT_EQ(list[i]["name"], "targets#" + std::to_string(targets));
    }
  }
  EXPECT_EQ(targets, 20);
}

TEST(CliInstances, TableHasOneLinePerInstance) {
  pendubench::Suite suite;
  std::string why;
  if (!LoadComparison(&suite, &why)) GTEST_SKIP() << why;
  const CliRun r = Pendubench("instances " + kComparison);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(r.out);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "suite comparison (" + kComparison + "): 22 instances");
  std::getline(in, line);
  EXPECT_EQ(line.rfind("name", 0), 0u);
  EXPECT_NE(line.find("target q (rad)"), std::string::npos);
  for (const pendubench::SuiteInstance& inst : suite.instances) {
    ASSERT_TRUE(std::getline(in, line));
    std::istringstream row(line);
    std::string name, group, links, passive, q1, q2;
    row >> name >> group >> links >> passive >> q1 >> q2;
    EXPECT_EQ(name, inst.problem_case.name);
    EXPECT_EQ(group, inst.group);
    EXPECT_EQ(links, "2");
    EXPECT_EQ(passive, "2");
    EXPECT_NEAR(std::stod(q1), inst.problem_case.target_q[0], 5e-5);
    EXPECT_NEAR(std::stod(q2), inst.problem_case.target_q[1], 5e-5);
  }
  EXPECT_FALSE(std::getline(in, line)) << line;
}

class InstancesRefuses : public ::testing::TestWithParam<CorpusEntry> {};
TEST_P(InstancesRefuses, WithExitCodeAndMessage) { pendubench::testing::ExpectRefused(GetParam()); }
INSTANTIATE_TEST_SUITE_P(Flags, InstancesRefuses, ::testing::ValuesIn(pendubench::testing::CorpusRows("instances")),
                         pendubench::testing::EntryName);

}  // namespace
