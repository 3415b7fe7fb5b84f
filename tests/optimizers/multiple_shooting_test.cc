// The multiple-shooting formulation (optimizers/multiple_shooting.h) and every method that solves it:
// the equalities' Jacobian against central differences on the Pendubot and on a three-link chain,
// the equalities vanish at a solution, and each method reaches eps0 on Case A, respects its budget
// and checks its options.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "core/objective.h"
#include "core/problem.h"
#include "optimizers/multiple_shooting.h"
#include "optimizers/optimizer.h"
#include "tests/core/test_cases.h"

namespace pendubench {
namespace {

// dg/dz of the formulation against central differences of g, at the start's z0 moved off the
// single-shooting trajectory (so the continuity rows are not all zero).
void ExpectJacobianMatchesDifferences(const SteeringProblem& problem, std::vector<double> theta, int segments) {
  Objective objective(problem, Budget{1000000, 0, 0});
  MultipleShooting shooting(objective, segments);
  std::vector<double> z;
  ASSERT_TRUE(shooting.Initialise(theta, &z));
  ASSERT_EQ(static_cast<int>(z.size()), shooting.variables());
  for (size_t j = theta.size(); j < z.size(); ++j) z[j] += 0.01 * std::sin(static_cast<double>(j));
  ASSERT_TRUE(shooting.At(z, true));
  const int m = shooting.equalities(), nz = shooting.variables();
  std::vector<double> jac(static_cast<size_t>(m) * nz);
  shooting.DenseJacobian(jac);
  int entries = 0;
  shooting.ForEachEntry(false, [&](int, int, double) { ++entries; });
  EXPECT_EQ(entries, shooting.nonzeros());
  const Bounds box = problem.bounds();
  double worst = 0;
  for (int c = 0; c < nz; ++c) {
    double h = 1e-6 * std::max(1.0, std::abs(z[c]));
    if (c < static_cast<int>(theta.size())) h = std::min(h, 0.5 * std::min(z[c] - box.lower[c], box.upper[c] - z[c]));
    std::vector<double> plus = z, minus = z;
    plus[c] += h;
    minus[c] -= h;
    ASSERT_TRUE(shooting.At(plus, false));
    const std::vector<double> gp = shooting.g();
    ASSERT_TRUE(shooting.At(minus, false));
    const std::vector<double> gm = shooting.g();
    for (int r = 0; r < m; ++r) {
      const double fd = (gp[r] - gm[r]) / (2 * h), exact = jac[static_cast<size_t>(r) * nz + c];
      worst = std::max(worst, std::abs(fd - exact) / std::max(1.0, std::abs(exact)));
    }
  }
  EXPECT_LT(worst, 1e-5) << segments << " segments";
}

TEST(MultipleShootingForm, JacobianMatchesCentralDifferencesOnThePendubot) {
  for (int segments : {1, 4, 7})
    ExpectJacobianMatchesDifferences(testing::CaseAProblem(), testing::PaperThetaCaseA(), segments);
}

TEST(MultipleShootingForm, JacobianMatchesCentralDifferencesOnAThreeLinkChain) {
  const SteeringProblem chain(testing::LoadNamedCase("three_link_passive_middle"));
  std::vector<double> theta = chain.layout().midpoint();
  for (size_t j = 0; j < theta.size(); ++j) theta[j] += 0.1 * std::cos(static_cast<double>(j));  // amplitudes off 0
  ExpectJacobianMatchesDifferences(chain, theta, 6);
}

// At the single-shooting states of a point the continuity rows vanish and the terminal rows are that
// point's terminal errors; the Objective saw one rollout for the initial states.
TEST(MultipleShootingForm, ContinuityHoldsOnTheSingleShootingTrajectory) {
  const SteeringProblem& problem = testing::CaseAProblem();
  Objective objective(problem, Budget{1000, 0, 0});
  MultipleShooting shooting(objective, 4);
  std::vector<double> z;
  ASSERT_TRUE(shooting.Initialise(testing::PaperThetaCaseA(), &z));
  EXPECT_EQ(shooting.variables(), 8 + 4 * 3);
  EXPECT_EQ(objective.cost(), 1);  // the single-shooting rollout of the initial states
  ASSERT_TRUE(shooting.At(z, false));
  EXPECT_EQ(objective.cost(), 2);
  for (int i = 0; i < 12; ++i) EXPECT_LT(std::abs(shooting.g()[i]), 1e-12) << i;
  const std::vector<double> terminal = testing::TerminalOf(problem, testing::PaperThetaCaseA());
  const std::vector<int> rows = problem.segments()->terminal_rows();
  const std::vector<double> target = problem.segments()->target_state();
  ASSERT_EQ(shooting.equalities(), 12 + static_cast<int>(rows.size()));
  double ft = 0;
  for (size_t t = 0; t < rows.size(); ++t) {
    const double g = shooting.g()[12 + t];
    EXPECT_NEAR(g, terminal[rows[t]] - target[rows[t]], 1e-12) << "terminal row " << rows[t];
    ft += g * g;
  }
  EXPECT_GT(ft, 0);
}

// A phase past its box is the same point wrapped into it (Problem::periods); any other entry past
// its bound is clamped; inside the box nothing moves. Every evaluation is inside the box.
TEST(MultipleShootingForm, WrapsPhasesIntoTheBoxAndClampsTheRest) {
  const SteeringProblem& problem = testing::CaseAProblem();  // theta = (w, A1..A4, phi2..phi4)
  Objective objective(problem, Budget{1000, 0, 0});
  MultipleShooting shooting(objective, 4);
  EXPECT_FALSE(shooting.wraps(0));
  EXPECT_FALSE(shooting.wraps(1));
  EXPECT_TRUE(shooting.wraps(5));
  EXPECT_TRUE(shooting.wraps(7));
  std::vector<double> z;
  ASSERT_TRUE(shooting.Initialise(testing::PaperThetaCaseA(), &z));
  EXPECT_EQ(shooting.Theta(z), testing::PaperThetaCaseA());
  std::vector<double> moved = z;
  moved[0] = 1.0;                    // w below its bound 2
  moved[5] += 2 * std::numbers::pi;  // phi2 one period up
  moved[7] -= 4 * std::numbers::pi;  // phi4 two periods down
  const std::vector<double> theta = shooting.Theta(moved);
  EXPECT_EQ(theta[0], 2.0);
  EXPECT_NEAR(theta[5], z[5], 1e-14);
  EXPECT_NEAR(theta[7], z[7], 1e-14);
  const Bounds box = problem.bounds();
  for (size_t j = 0; j < theta.size(); ++j) {
    EXPECT_GE(theta[j], box.lower[j]) << j;
    EXPECT_LE(theta[j], box.upper[j]) << j;
  }
}

// ---- Every method on the multiple-shooting form ----

class MultipleShootingMethod : public ::testing::TestWithParam<std::string> {};

std::vector<double> Midpoint() { return testing::CaseAProblem().layout().midpoint(); }

Result SolveCaseA(const std::string& method, const OptionMap& options, std::optional<std::vector<double>> start,
                  long budget = 20000) {
  const SteeringProblem& problem = testing::CaseAProblem();
  RunContext run;
  run.start = std::move(start);
  Objective objective(problem, Budget{budget, 0, problem.eps0()});
  return MakeOptimizer(method, options)->Run(objective, run);
}

TEST_P(MultipleShootingMethod, ReachesEps0OnCaseAFromPrintedSolution) {
  for (const char* segments : {"4", "1"}) {
    const Result r = SolveCaseA(GetParam(), {{"segments", segments}}, testing::PaperThetaCaseA());
    EXPECT_TRUE(r.success) << segments << " segments: " << r.BriefReport();
    EXPECT_EQ(r.status, Status::kTargetReached) << r.message;
    EXPECT_LE(r.cost, 20000);
  }
}

// From the box midpoint (the default start: every amplitude zero) single shooting converges to a
// useless stationary point (verified ft 1.25e-3); Ipopt on multiple shooting finds a path to eps0.
// Levenberg-Marquardt on the same equalities does not (it stops at a local minimum of |g|^2 near
// the start, verified ft about 2e-3): it is a method for many short solves from spread starts
// (portfolio's on the Pendubot), not for one from a zero-torque start.
TEST(MultipleShootingMethod, IpoptReachesEps0OnCaseAFromTheMidpoint) {
  const Result r = SolveCaseA("ipopt.multiple_shooting", {}, Midpoint());
  EXPECT_TRUE(r.success) << r.BriefReport();
  EXPECT_EQ(r.status, Status::kTargetReached) << r.message;
  EXPECT_LE(r.cost, 20000);
}

TEST_P(MultipleShootingMethod, BudgetOvershootIsBoundedAndOptionsAreChecked) {
  const auto optimizer = MakeOptimizer(GetParam(), {});
  for (long budget : {1L, 15L, 60L}) {
    const Result r = SolveCaseA(GetParam(), {}, Midpoint(), budget);  // needs hundreds
    EXPECT_EQ(r.status, Status::kBudgetExhausted) << budget << " " << r.message;
    EXPECT_LE(r.cost, budget + optimizer->MaxBatchCost(8)) << budget;
    EXPECT_FALSE(r.theta.empty());
  }
  EXPECT_THROW(MakeOptimizer(GetParam(), {{"segments", "0"}}), OptionError);
  Case coarse = testing::LoadNamedCase("case_a");
  coarse.integrator.steps = 40;  // fewer steps than segments
  const SteeringProblem problem(coarse);
  Objective objective(problem, Budget{1000, 0, problem.eps0()});
  try {
    MakeOptimizer(GetParam(), {{"segments", "64"}})->Run(objective, RunContext{});
    ADD_FAILURE() << "64 segments accepted on 40 steps";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("segments"), std::string::npos) << e.what();
  }
  EXPECT_EQ(objective.cost(), 0);
}

INSTANTIATE_TEST_SUITE_P(Methods, MultipleShootingMethod,
                         ::testing::Values("ipopt.multiple_shooting", "ceres.lm.multiple_shooting"),
                         [](const auto& info) {
                           std::string name = info.param;
                           std::replace(name.begin(), name.end(), '.', '_');
                           return name;
                         });

TEST(MultipleShootingMethod, IpoptIsSerialAndCeresIsNot) {
  EXPECT_TRUE(FindOptimizer("ipopt.multiple_shooting").serial_only);
  EXPECT_FALSE(FindOptimizer("ceres.lm.multiple_shooting").serial_only);
}

}  // namespace
}  // namespace pendubench
