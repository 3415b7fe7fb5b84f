// Ceres adapter: solves smooth least squares, stays in the box, respects the budget, maps failures
// to a status, and refines the paper's printed Case A solution to eps0 (verified by CVODES).
#include <gtest/gtest.h>

#include "core/objective.h"
#include "core/problem.h"
#include "optimizers/optimizer.h"
#include "tests/core/test_cases.h"
#include "tests/optimizers/recording_problem.h"
#include "tests/optimizers/test_problems.h"

namespace pendubench {
namespace {

using testing::RecordingProblem;

class CeresTest : public ::testing::TestWithParam<std::string> {};

TEST_P(CeresTest, SolvesSmoothProblemsInsideTheBox) {
  const testing::ShiftedSphere sphere(4);
  const testing::Rosenbrock rosenbrock;
  for (const Problem* p : {static_cast<const Problem*>(&sphere), static_cast<const Problem*>(&rosenbrock)}) {
    const RecordingProblem recorded(*p);
    Objective objective(recorded, Budget{2000, 0, p->eps0()});
    const Result r = MakeOptimizer(GetParam(), {})->Run(objective, RunContext{});
    EXPECT_TRUE(r.success) << GetParam() << ": " << r.BriefReport();
    EXPECT_EQ(r.status, Status::kTargetReached) << r.message;
    EXPECT_EQ(recorded.violations(), 0);
    EXPECT_LE(r.cost, 2000);
    EXPECT_EQ(r.backend_reason.rfind("USER_SUCCESS", 0), 0u) << r.backend_reason;
  }
}

TEST_P(CeresTest, ConvergesWithoutTargetAndReportsCeresTermination) {
  const testing::Rosenbrock rosenbrock;
  Objective objective(rosenbrock, Budget{5000, 0, 0});  // no target: Ceres' own test must stop it
  const Result r = MakeOptimizer(GetParam(), {})->Run(objective, RunContext{});
  EXPECT_EQ(r.status, Status::kConverged) << r.message;
  EXPECT_EQ(r.backend_code, 0);  // ceres::CONVERGENCE
  EXPECT_LT(r.ft, 1e-20);
  EXPECT_NEAR(r.theta[0], 1.0, 1e-8);
}

TEST_P(CeresTest, IterationLimitIsStalled) {
  const testing::Rosenbrock rosenbrock;
  Objective objective(rosenbrock, Budget{5000, 0, 0});
  const Result r = MakeOptimizer(GetParam(), {{"max_num_iterations", "2"}})->Run(objective, RunContext{});
  EXPECT_EQ(r.status, Status::kStalled) << r.message;
  EXPECT_EQ(r.backend_code, 1);  // ceres::NO_CONVERGENCE
}

TEST_P(CeresTest, BudgetOvershootIsAtMostOneJacobian) {
  const SteeringProblem problem(testing::LoadNamedCase("case_a"));
  const auto optimizer = MakeOptimizer(GetParam(), {});
  for (long budget : {1L, 10L, 25L, 60L}) {
    Objective objective(problem, Budget{budget, 0, problem.eps0()});
    RunContext run;
    run.verify = false;
    const Result r = optimizer->Run(objective, run);
    EXPECT_EQ(r.status, Status::kBudgetExhausted) << budget;
    EXPECT_GE(r.cost, budget);
    EXPECT_LE(r.cost, budget + optimizer->MaxBatchCost(problem.num_parameters())) << budget;
  }
}

TEST_P(CeresTest, NanProblemGivesNumericalFailure) {
  const testing::NanProblem nan;
  Objective objective(nan, Budget{1000, 0, nan.eps0()});
  const Result r = MakeOptimizer(GetParam(), {})->Run(objective, RunContext{});
  EXPECT_EQ(r.status, Status::kNumericalFailure) << r.message;
  EXPECT_FALSE(r.success);
}

TEST_P(CeresTest, RefusesUnknownAndInvalidOptions) {
  try {
    MakeOptimizer(GetParam(), {{"no_such_option", "1"}});
    FAIL() << "accepted an unknown option";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_option"), std::string::npos);
  }
  EXPECT_THROW(MakeOptimizer(GetParam(), {{"max_num_iterations", "0"}}), OptionError);
  EXPECT_THROW(MakeOptimizer(GetParam(), {{"linear_solver", "sparse_schur"}}), OptionError);
}

TEST_P(CeresTest, RefinesPrintedCaseASolutionToEps0) {
  const SteeringProblem problem(testing::LoadNamedCase("case_a"));
  const RecordingProblem recorded(problem);
  RunContext run;
  run.start = testing::PaperThetaCaseA();
  Objective a(recorded, Budget{20000, 0, problem.eps0()});
  const Result r = MakeOptimizer(GetParam(), {})->Run(a, run);
  EXPECT_TRUE(r.success) << r.BriefReport();
  EXPECT_LE(r.verified.ft, 1e-10);
  EXPECT_LE(r.cost, 20000);
  EXPECT_EQ(recorded.violations(), 0);
  // A refinement, not a jump to another solution: stays near the printed values (all but phi4,
  // which has almost no effect while A4 stays near its printed 0).
  for (size_t j = 0; j + 1 < r.theta.size(); ++j) EXPECT_NEAR(r.theta[j], (*run.start)[j], 0.3) << j;
  EXPECT_LT(std::abs(r.theta[4]), 0.05);
  // Same seed, same result (Ceres is deterministic single-threaded).
  Objective b(problem, Budget{20000, 0, problem.eps0()});
  const Result again = MakeOptimizer(GetParam(), {})->Run(b, run);
  EXPECT_EQ(again.theta, r.theta);
  EXPECT_EQ(again.cost, r.cost);
}

INSTANTIATE_TEST_SUITE_P(Strategies, CeresTest, ::testing::Values("ceres.lm", "ceres.dogleg"),
                         [](const auto& info) { return info.param == "ceres.lm" ? "lm" : "dogleg"; });

TEST(CeresRegistry, InfoSaysLocalGradient) {
  for (const char* name : {"ceres.lm", "ceres.dogleg"}) {
    const OptimizerInfo& info = FindOptimizer(name);
    EXPECT_TRUE(info.local);
    EXPECT_TRUE(info.uses_gradient);
    EXPECT_EQ(info.family, "ceres");
  }
}

}  // namespace
}  // namespace pendubench
