// `solve` refusing bad input before any search: the rows of tests/corpus/cli/solve.txt.
#include <gtest/gtest.h>

#include "cli_run.h"

namespace {

using pendubench::testing::CorpusEntry;

class SolveRefuses : public ::testing::TestWithParam<CorpusEntry> {};
TEST_P(SolveRefuses, WithExitCodeAndMessage) { pendubench::testing::ExpectRefused(GetParam()); }
INSTANTIATE_TEST_SUITE_P(Flags, SolveRefuses, ::testing::ValuesIn(pendubench::testing::CorpusRows("solve")),
                         pendubench::testing::EntryName);

}  // namespace

namespace {

// Two links with joint 1 passive: the target the refusal names (the reachable q1 for q2 = 0.5,
// tests/corpus/case/target-unreachable-passive-first.toml) is one `solve` reaches and verifies.
TEST(Solve, APassiveFirstTargetOnTheMomentumCurveSolves) {
  const std::string refused = pendubench::testing::CorpusDir() + "/case/target-unreachable-passive-first.toml";
  const pendubench::testing::CliRun no = pendubench::testing::Pendubench("solve " + refused + " --budget 100");
  ASSERT_EQ(no.exit_code, 2) << no.err;
  const std::string key = "set target.q = [";
  const size_t at = no.err.find(key);
  ASSERT_NE(at, std::string::npos) << no.err;
  const std::string target = no.err.substr(at + key.size(), no.err.find(']', at) - at - key.size());
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("pendubench_reachable_" + std::to_string(::getpid()) + ".toml");
  std::ifstream in(refused);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text = text.substr(text.find('\n') + 1);  // the corpus header line
  text.replace(text.find("q = [0.3, 0.5]"), 14, "q = [" + target + "]");
  std::ofstream(file) << text;
  const pendubench::testing::CliRun yes =
      pendubench::testing::Pendubench("solve " + file.string() + " --optimizer portfolio --seed 1 --budget 24000");
  std::filesystem::remove(file);
  EXPECT_EQ(yes.exit_code, 0) << yes.err;
  EXPECT_NE(yes.out.find("success yes"), std::string::npos) << yes.out;
}

}  // namespace
