// `pendubench optimal` as a user meets it: a verified Case A optimum with its files, and bad options
// turned into one line on stderr with exit code 2 and no output folder.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/experiments/cli/cli_run.h"

namespace {

using pendubench::testing::CliRun;
using pendubench::testing::Pendubench;

std::string CaseA() { return std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/cases/case_a.toml"; }

TEST(CliOptimal, CaseAEffortIsVerifiedAndWritesItsFiles) {
  const auto dir = std::filesystem::temp_directory_path() / ("pendubench_optimal_" + std::to_string(::getpid()));
  const CliRun r = Pendubench("optimal " + CaseA() + " --objective effort --tf 1.3749 --json --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["success"].get<bool>());
  EXPECT_LE(j["verified"]["ft"].get<double>(), 1e-10);
  EXPECT_EQ(j["verified"]["integrator"], "cvodes");
  EXPECT_TRUE(j["mesh"]["agrees"].get<bool>());
  EXPECT_EQ(j["intervals"], 100);  // the default
  EXPECT_EQ(j["mesh"]["intervals"], 200);
  EXPECT_EQ(j["interpolation"], "hermite_simpson_quadratic");
  std::ifstream controls(dir / "controls.csv");
  std::string first, header;
  std::getline(controls, first);
  std::getline(controls, header);
  EXPECT_EQ(first.rfind("# interpolation: hermite_simpson_quadratic", 0), 0u);
  EXPECT_EQ(header, "t_s,u_nm,node");
  EXPECT_TRUE(std::filesystem::exists(dir / "trajectory.csv"));
  const auto report = nlohmann::json::parse(std::ifstream(dir / "report.json"));
  EXPECT_EQ(report["objective_value"], j["objective_value"]);
  std::filesystem::remove_all(dir);
}

TEST(CliOptimal, BadOptionsExitWithCode2AndWriteNothing) {
  const auto dir = std::filesystem::temp_directory_path() / ("pendubench_optimal_bad_" + std::to_string(::getpid()));
  const std::string out = " --out " + dir.string();
  struct Bad {
    std::string args, says;
  };
  const Bad cases[] = {
      {"--objective fastest --tf 1", "fastest"},           // not an objective
      {"--objective effort", "--tf"},                      // effort without a time
      {"--objective time --tf 1", "--umax"},               // time without a torque bound
      {"--objective effort --tf -1", "--tf"},              // negative time
      {"--objective effort --tf 1 --knots 1", "--knots"},  // too few intervals
      {"--objective effort --tf 1 --umax 0", "--umax"},    // zero torque bound
      {"--objective effort --tf 1 --start-from /nonexistent/solution.toml", "/nonexistent/solution.toml"},
      {"--objective effort --tf 1 --instance targets#1", "targets#1"},  // a case file is not a suite
  };
  for (const Bad& b : cases) {
    const CliRun r = Pendubench("optimal " + CaseA() + " " + b.args + out);
    EXPECT_EQ(r.exit_code, 2) << b.args << ": " << r.err;
    EXPECT_NE(r.err.find(b.says), std::string::npos) << b.args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir)) << b.args;
  }
  const CliRun chain = Pendubench("optimal " + std::string(PENDUBENCH_SOURCE_DIR) +
                                  "/experiments/cases/three_link_passive_middle.toml --objective effort --tf 1" + out);
  EXPECT_EQ(chain.exit_code, 2);
  EXPECT_NE(chain.err.find("two-link"), std::string::npos) << chain.err;
  const CliRun missing = Pendubench("optimal /nonexistent/case.toml --objective effort --tf 1" + out);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("/nonexistent/case.toml"), std::string::npos) << missing.err;
}

}  // namespace
