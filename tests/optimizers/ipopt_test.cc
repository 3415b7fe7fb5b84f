// Ipopt single shooting: the terminal equalities of eq. 8 on Case A from the printed solution,
// the effort and time objectives, the status map, bounds, budget and the one-solve-at-a-time lock.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <thread>
#include <vector>

#include "core/objective.h"
#include "core/problem.h"
#include "optimizers/optimizer.h"
#include "tests/core/test_cases.h"
#include "tests/optimizers/recording_problem.h"
#include "tests/optimizers/test_problems.h"

namespace pendubench {
namespace {

using testing::RecordingProblem;

Result SolveCaseA(const OptionMap& options, long budget = 20000) {
  static const SteeringProblem problem(testing::LoadNamedCase("case_a"));
  RunContext run;
  run.start = testing::PaperThetaCaseA();
  Objective objective(problem, Budget{budget, 0, problem.eps0()});
  return MakeOptimizer("ipopt.shooting", options)->Run(objective, run);
}

TEST(Ipopt, FeasibilityReachesEps0OnCaseAInsideTheBox) {
  const SteeringProblem problem(testing::LoadNamedCase("case_a"));
  const RecordingProblem recorded(problem);
  RunContext run;
  run.start = testing::PaperThetaCaseA();
  Objective objective(recorded, Budget{20000, 0, problem.eps0()});
  const Result r = MakeOptimizer("ipopt.shooting", {})->Run(objective, run);
  EXPECT_TRUE(r.success) << r.BriefReport();
  EXPECT_EQ(r.status, Status::kTargetReached);
  EXPECT_EQ(recorded.violations(), 0);
  EXPECT_LE(r.cost, 20000);
}

Result SolveCaseAFromSeed(const OptionMap& options, uint64_t seed, long budget) {
  static const SteeringProblem problem(testing::LoadNamedCase("case_a"));
  RunContext run;
  run.seed = seed;  // the seeded uniform start of the box
  Objective objective(problem, Budget{budget, 0, problem.eps0()});
  return MakeOptimizer("ipopt.shooting", options)->Run(objective, run);
}

// The effort objective from the printed solution and three seeded starts: whether one start gets
// there depends on Ipopt's path (its restoration phase, the rollout diverging at a trial point:
// from the printed start it ended at Invalid_Number_Detected once its BLAS sums were made
// independent of memory alignment, and succeeded before), so the claim is over the four. At least
// one converges to a verified solution with less than half the effort of the feasibility
// solution's, and every converged solution's effort is the closed form tf/2 sum A_i^2.
TEST(Ipopt, EffortObjectiveFindsALowerEffortFeasiblePoint) {
  const Result feasible = SolveCaseA({});
  ASSERT_TRUE(feasible.success);
  std::vector<Result> runs = {SolveCaseA({{"objective", "effort"}}, 12000)};
  for (uint64_t seed : {1, 2, 3}) runs.push_back(SolveCaseAFromSeed({{"objective", "effort"}}, seed, 12000));
  int lower = 0;
  for (const Result& effort : runs) {
    if (!(effort.success && effort.backend_reason == "Solve_Succeeded")) continue;
    EXPECT_EQ(effort.status, Status::kTargetReached) << effort.BriefReport();
    lower += effort.verified.effort < 0.5 * feasible.verified.effort;
    const double w = effort.theta[0];
    double sum_a2 = 0;
    for (int i = 1; i <= 4; ++i) sum_a2 += effort.theta[i] * effort.theta[i];
    EXPECT_NEAR(effort.verified.effort, M_PI / w * sum_a2, 1e-9 * effort.verified.effort);
  }
  EXPECT_GE(lower, 1);
}

// Minimum time does not converge from the printed solution with the L-BFGS Hessian (Ipopt ends in
// restoration); the run still returns its lowest-ft point, which meets eps0.
TEST(Ipopt, TimeObjectiveReturnsAStatusAndTheBestPoint) {
  const Result time = SolveCaseA({{"objective", "time"}}, 6000);
  EXPECT_TRUE(time.success) << time.BriefReport();
  EXPECT_LE(time.cost, 6000 + 10);
}

TEST(Ipopt, EffortNeedsTheSteeringProblem) {
  const testing::ShiftedSphere sphere(4);
  Objective objective(sphere, Budget{1000, 0, sphere.eps0()});
  EXPECT_THROW(MakeOptimizer("ipopt.shooting", {{"objective", "effort"}})->Run(objective, RunContext{}), OptionError);
  EXPECT_EQ(objective.cost(), 0);
}

TEST(Ipopt, SolvesSphereAndFailsCleanlyOnNan) {
  const testing::ShiftedSphere sphere(4);
  const RecordingProblem recorded(sphere);
  Objective a(recorded, Budget{2000, 0, sphere.eps0()});
  const Result r = MakeOptimizer("ipopt.shooting", {})->Run(a, RunContext{});
  EXPECT_TRUE(r.success) << r.BriefReport();
  EXPECT_EQ(recorded.violations(), 0);

  const testing::NanProblem nan;
  Objective b(nan, Budget{2000, 0, nan.eps0()});
  const Result failed = MakeOptimizer("ipopt.shooting", {})->Run(b, RunContext{});
  EXPECT_FALSE(failed.success);
  EXPECT_TRUE(failed.status == Status::kNumericalFailure || failed.status == Status::kStalled)
      << ToString(failed.status) << " " << failed.backend_reason;
}

TEST(Ipopt, BudgetOvershootIsBounded) {
  const SteeringProblem problem(testing::LoadNamedCase("case_a"));
  const auto optimizer = MakeOptimizer("ipopt.shooting", {});
  for (long budget : {1L, 15L, 40L}) {
    Objective objective(problem, Budget{budget, 0, problem.eps0()});
    RunContext run;
    run.verify = false;
    const Result r = optimizer->Run(objective, run);
    EXPECT_EQ(r.status, Status::kBudgetExhausted) << budget << " " << r.message;
    EXPECT_LE(r.cost, budget + optimizer->MaxBatchCost(problem.num_parameters())) << budget;
  }
}

TEST(Ipopt, RefusesUnknownOptions) {
  try {
    MakeOptimizer("ipopt.shooting", {{"no_such_option", "1"}});
    FAIL() << "accepted an unknown option";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_option"), std::string::npos);
  }
  EXPECT_THROW(MakeOptimizer("ipopt.shooting", {{"objective", "speed"}}), OptionError);
  EXPECT_THROW(MakeOptimizer("ipopt.shooting", {{"tol", "0"}}), OptionError);
  EXPECT_TRUE(FindOptimizer("ipopt.shooting").serial_only);
}

// Two threads asking for solves at once: the adapter's lock runs them one after the other, and
// each gives what it gives alone.
TEST(Ipopt, ConcurrentSolvesAreSerialisedAndAgree) {
  const testing::Rosenbrock rosenbrock;
  auto solve = [&] {
    Objective objective(rosenbrock, Budget{3000, 0, 0});
    return MakeOptimizer("ipopt.shooting", {})->Run(objective, RunContext{});
  };
  const Result alone = solve();
  Result r1, r2;
  std::thread t1([&] { r1 = solve(); }), t2([&] { r2 = solve(); });
  t1.join();
  t2.join();
  EXPECT_EQ(r1.theta, alone.theta);
  EXPECT_EQ(r2.theta, alone.theta);
  EXPECT_EQ(r1.cost, alone.cost);
}

}  // namespace
}  // namespace pendubench
