// `pendubench optimal` as a user meets it: verified Case A and three-link optima with their files,
// mesh refinement when the first mesh misses eps0, the shooting polish that verifies a converged
// solution at its own mesh (a two-link arm, a chain), Case A's minimum time verified without
// chattering near the unregularised tf, and bad options (limits of --tf and --umax included)
// turned into one line on stderr with exit code 2 and no output folder.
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
  // At 200 intervals the scheme's error leaves ft near 2e-8 (joint 2 passive, tf 2.868 s): without
  // the polish (which would verify the 200 solution itself) the 400 solution is checked in its
  // place, and both reference figures meet eps0.
  const auto dir = std::filesystem::temp_directory_path() / ("pendubench_optimal_3_" + std::to_string(::getpid()));
  const CliRun r = Pendubench("optimal " + std::string(PENDUBENCH_SOURCE_DIR) +
                              "/experiments/cases/three_link_passive_middle.toml --objective effort --tf 2.868 "
                              "--knots 200 --max-knots 400 --no-polish --json --out " +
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

TEST(CliOptimal, CaseAMinimumTimeIsVerifiedWithoutChatteringNearTheUnregularisedTf) {
  // At |u| <= 12.18 the minimum-time torque is bang-bang with a singular arc; unregularised, its
  // knots and midpoints chatter there (68 sign changes at 100 intervals) and the interpolant
  // re-simulated ends at ft 6.8e-9. The regularised continuation keeps a torque that switches twice
  // and turns nowhere else; its tf is within 0.5% of the unregularised transcription's (0.8103 s).
  const CliRun r = Pendubench("optimal " + CaseA() + " --objective time --umax 12.18 --max-knots 100 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["success"].get<bool>());
  EXPECT_LE(j["verified"]["ft"].get<double>(), 1e-10);
  EXPECT_LE(j["verified"]["ft_check"].get<double>(), 1e-10);
  EXPECT_EQ(j["intervals"], 100);
  const auto& reg = j["regularisation"];
  const double tf = j["tf_s"].get<double>(), plain = reg["unregularised_tf_s"].get<double>();
  EXPECT_TRUE(reg["unregularised_converged"].get<bool>());
  EXPECT_NEAR(plain, 0.8103, 5e-4);
  EXPECT_GE(tf, plain);
  EXPECT_LE(tf, plain * 1.005);
  EXPECT_GT(reg["unregularised_sign_changes"].get<int>(), 20);  // the chattering it replaces
  EXPECT_LE(j["torque_sign_changes"][0].get<int>(), 4);
  EXPECT_EQ(j["torque_reversals"][0].get<int>(), 0);
  // Bang-bang switches cost 2 umax each: a few of them, not one per node.
  EXPECT_LE(j["torque_node_variation_nm"][0].get<double>(), 8 * 12.18);
  EXPECT_LE(j["peak_torque_nm"].get<double>(), 12.18);
  // Unregularised, the same mesh chatters: the criterion above can fail.
  const CliRun plain_run =
      Pendubench("optimal " + CaseA() + " --objective time --umax 12.18 --max-knots 100 --regularisation 0 --json");
  ASSERT_EQ(plain_run.exit_code, 0) << plain_run.err;
  const auto p = nlohmann::json::parse(plain_run.out);
  EXPECT_TRUE(p["regularisation"].is_null());
  EXPECT_GT(p["torque_node_variation_nm"][0].get<double>(), 8 * 12.18);
}

// A two-link arm (Case A with a lighter, shorter second link) whose minimum effort at tf 1.8 s
// converges at 100 intervals (max defect 3e-14, the 2N mesh agrees to 4e-6) and whose interpolant
// re-simulated ends at ft 6.6e-10, above eps0: the polish verifies it at 100 intervals.
std::string ArmB(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "arm_b.toml").string();
  std::ofstream(path) << R"(name = "arm_b"
[model.link1]
m = 1.0
L = 1.0
Lc = 0.5
I = 0.333
inertia_about = "joint"
[model.link2]
m = 0.8
L = 0.6
Lc = 0.3
I = 0.12
inertia_about = "joint"
[start]
q = [0.0, 0.0]
dq = [0.0, 0.0]
[target]
q = [0.5, -1.0]
[controller]
harmonics = 4
w = [2.0, 10.0]
amplitude = [-10.0, 10.0]
phase = [0.0, 6.283185307179586]
fixed = { phi1 = 0.0 }
[fitness]
beta1 = 0.001
beta2 = 0.001
eps0 = 1e-10
)";
  return path;
}

TEST(CliOptimal, TwoLinkArmMissingEps0AtItsMeshIsPolishedUntilVerified) {
  const auto dir = std::filesystem::temp_directory_path() / ("pendubench_optimal_b_" + std::to_string(::getpid()));
  const std::string arm = ArmB(dir);
  const std::string args = "optimal " + arm + " --objective effort --tf 1.8 --max-knots 100 --json";
  const CliRun before = Pendubench(args + " --no-polish");
  ASSERT_EQ(before.exit_code, 0) << before.err;
  const auto b = nlohmann::json::parse(before.out);
  ASSERT_TRUE(b["ipopt"]["converged"].get<bool>());
  EXPECT_TRUE(b["mesh"]["agrees"].get<bool>());
  EXPECT_GT(b["verified"]["ft"].get<double>(), 1e-10);  // the failure the polish mends
  EXPECT_FALSE(b["success"].get<bool>());
  EXPECT_FALSE(b["polish"]["applied"].get<bool>());
  const CliRun after = Pendubench(args);
  ASSERT_EQ(after.exit_code, 0) << after.err;
  const auto a = nlohmann::json::parse(after.out);
  EXPECT_TRUE(a["success"].get<bool>());
  EXPECT_EQ(a["intervals"], 100);  // at its own mesh, no refinement
  EXPECT_TRUE(a["polish"]["applied"].get<bool>());
  EXPECT_LE(a["verified"]["ft"].get<double>(), 1e-12);
  EXPECT_LE(a["verified"]["ft_check"].get<double>(), 1e-12);
  // A correction, not another torque: its effort is the optimum's to 1e-5.
  EXPECT_LT(a["polish"]["max_change_nm"].get<double>(), 1e-2);
  EXPECT_NEAR(a["effort"].get<double>(), a["objective_value"].get<double>(), 1e-5 * a["objective_value"].get<double>());
  std::filesystem::remove_all(dir);
}

TEST(CliOptimal, ChainMissingEps0AtItsMeshIsPolishedUntilVerified) {
  // Three links, joint 2 passive: at 100 intervals the interpolant ends at ft 5e-6.
  const CliRun r = Pendubench("optimal " + std::string(PENDUBENCH_SOURCE_DIR) +
                              "/experiments/cases/three_link_passive_middle.toml --objective effort --tf 2.868 "
                              "--max-knots 100 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["intervals"], 100);
  EXPECT_TRUE(j["polish"]["applied"].get<bool>());
  EXPECT_GT(j["polish"]["ft_before"].get<double>(), 1e-8);
  EXPECT_TRUE(j["success"].get<bool>());
  EXPECT_LE(j["verified"]["ft"].get<double>(), 1e-12);
  EXPECT_LE(j["verified"]["ft_check"].get<double>(), 1e-12);
}

TEST(CliOptimal, ChainMinimumTimeWithoutASingularArcIsReportedUnregularisedAndVerified) {
  // Three links at |u| <= 6: the minimum-time torques are plain bang-bang (nothing to smooth); the
  // regularised solution would cost 2% in tf, so the unregularised one is reported, polished from
  // ft 3e-5 until verified at 100 intervals.
  const CliRun r = Pendubench("optimal " + std::string(PENDUBENCH_SOURCE_DIR) +
                              "/experiments/cases/three_link_passive_middle.toml --objective time --umax 6 "
                              "--max-knots 100 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["success"].get<bool>());
  EXPECT_EQ(j["intervals"], 100);
  EXPECT_EQ(j["regularisation"]["effort_weight"], 0.0);
  EXPECT_EQ(j["regularisation"]["stopped"], "unregularised does not zigzag");
  EXPECT_NEAR(j["tf_s"].get<double>(), j["regularisation"]["unregularised_tf_s"].get<double>(), 1e-3);
  for (const auto& reversals : j["torque_reversals"]) EXPECT_LE(reversals.get<int>(), 8);
  EXPECT_LE(j["verified"]["ft"].get<double>(), 1e-10);
  EXPECT_LE(j["verified"]["ft_check"].get<double>(), 1e-10);
}

TEST(CliOptimal, BadOptionsExitWithCode2AndWriteNothing) {
  const auto dir = std::filesystem::temp_directory_path() / ("pendubench_optimal_bad_" + std::to_string(::getpid()));
  const std::string out = " --out " + dir.string();
  struct Bad {
    std::string args, says;
  };
  const Bad cases[] = {
      {"--objective fastest --tf 1", "fastest"},                                          // not an objective
      {"--objective effort", "--tf"},                                                     // effort without a time
      {"--objective time --tf 1", "--umax"},                                              // time without a torque bound
      {"--objective effort --tf -1", "--tf"},                                             // negative time
      {"--objective effort --tf 1 --knots 1", "--knots"},                                 // too few intervals
      {"--objective effort --tf 1 --umax 0", "--umax"},                                   // zero torque bound
      {"--objective effort --tf 1001", "--tf: must be a finite number > 0 and <= 1000"},  // beyond the time limit
      {"--objective effort --tf 1e300", "--tf"},
      {"--objective time --tf 5000 --umax 10", "--tf"},  // the time objective's guess too
      {"--objective time --umax 1e7", "--umax: must be a finite number > 0 and <= 1e+06"},  // beyond the torque limit
      {"--objective effort --tf 1 --umax inf", "--umax"},
      {"--objective time --umax 10 --regularisation 2", "--regularisation"},
      {"--objective time --umax 10 --regularisation -1", "--regularisation"},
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
