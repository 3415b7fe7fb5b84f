// `pendubench optimal` as a user meets it: verified Case A and three-link optima with their files,
// mesh refinement when the first mesh misses eps0, and bad options turned into one line on stderr
// with exit code 2 and no output folder.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <cmath>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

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
  EXPECT_EQ(header, "t_s,tau1_nm,node");  // the chain's name at n = 2
  EXPECT_TRUE(std::filesystem::exists(dir / "trajectory.csv"));
  const auto report = nlohmann::json::parse(std::ifstream(dir / "report.json"));
  EXPECT_EQ(report["objective_value"], j["objective_value"]);
  std::filesystem::remove_all(dir);
}

TEST(CliOptimal, ThreeLinkEffortIsRefinedUntilVerifiedAndNeverDrivesThePassiveJoint) {
  // At 200 intervals the scheme's error leaves ft near 2e-8 (joint 2 passive, tf 2.868 s): the 400
  // solution is checked in its place, and both reference figures meet eps0.
  const auto dir = std::filesystem::temp_directory_path() / ("pendubench_optimal_3_" + std::to_string(::getpid()));
  const CliRun r = Pendubench("optimal " + std::string(PENDUBENCH_SOURCE_DIR) +
                              "/experiments/cases/three_link_passive_middle.toml --objective effort --tf 2.868 "
                              "--knots 200 --max-knots 400 --json --out " +
                              dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["links"], 3);
  EXPECT_EQ(j["active_joints"], nlohmann::json::array({1, 3}));
  EXPECT_EQ(j["intervals_tried"], nlohmann::json::array({200, 400}));
  EXPECT_EQ(j["intervals"], 400);
  EXPECT_EQ(j["mesh"]["intervals"], 800);
  EXPECT_TRUE(j["success"].get<bool>());
  EXPECT_FALSE(j["marginal"].get<bool>());
  EXPECT_LE(j["verified"]["ft"].get<double>(), 1e-10);
  EXPECT_LE(j["verified"]["ft_check"].get<double>(), 1e-10);
  EXPECT_TRUE(j["mesh"]["agrees"].get<bool>());
  EXPECT_LT(j["objective_value"].get<double>(), 65.6);  // the committed Fourier solution's effort
  std::ifstream controls(dir / "controls.csv");
  std::string first, header;
  std::getline(controls, first);
  std::getline(controls, header);
  EXPECT_EQ(header, "t_s,tau1_nm,tau3_nm,node");
  // trajectory.csv: t_s, q1..q3, dq1..dq3, then the active joints' torques only (joint 2 is passive:
  // no torque column), energy, momentum; the torques are those of controls.csv's interpolant.
  std::ifstream trajectory(dir / "trajectory.csv");
  std::string line;
  std::getline(trajectory, line);
  EXPECT_EQ(line, "t_s,q1,q2,q3,dq1,dq2,dq3,tau1_nm,tau3_nm,energy_j,momentum");
  int rows = 0;
  while (std::getline(trajectory, line)) {
    std::vector<std::string> cells;
    std::stringstream cs(line);
    for (std::string cell; std::getline(cs, cell, ',');) cells.push_back(cell);
    ASSERT_EQ(cells.size(), 11u);
    EXPECT_TRUE(std::isfinite(std::stod(cells[7])) && std::isfinite(std::stod(cells[8]))) << line;
    ++rows;
  }
  EXPECT_GT(rows, 500);  // every 5 ms over 2.868 s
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
  const CliRun missing = Pendubench("optimal /nonexistent/case.toml --objective effort --tf 1" + out);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("/nonexistent/case.toml"), std::string::npos) << missing.err;
}

}  // namespace
