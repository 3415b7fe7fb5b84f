// Meta-optimizers: restarts and hybrid share one Objective with their inner methods, pass prefixed
// options through, refuse bad ones, respect the budget and the phase cap, and are seed-determined.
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

RunContext Seeded(uint64_t seed) {
  RunContext run;
  run.seed = seed;
  return run;
}

std::string OptionErrorOf(const std::string& name, const OptionMap& options) {
  try {
    MakeOptimizer(name, options);
  } catch (const OptionError& e) {
    return e.what();
  }
  return "";
}

TEST(Restarts, RunsUntilBudgetFromSeededStartsInsideTheBox) {
  const testing::Rosenbrock rosenbrock;
  const RecordingProblem recorded(rosenbrock);
  // No target and a short inner run: restarts continue until the budget.
  Objective a(recorded, Budget{600, 0, 0});
  const auto optimizer = MakeOptimizer("restarts", {{"local.max_num_iterations", "3"}});
  const Result r = optimizer->Run(a, Seeded(7));
  EXPECT_EQ(r.status, Status::kBudgetExhausted) << r.message;
  EXPECT_GT(r.backend_code, 5);  // number of runs
  EXPECT_LE(r.cost, 600 + optimizer->MaxBatchCost(2));
  EXPECT_EQ(recorded.violations(), 0);
  // Same seed: identical; another seed: other starts.
  Objective b(rosenbrock, Budget{600, 0, 0});
  const Result same = optimizer->Run(b, Seeded(7));
  EXPECT_EQ(same.theta, r.theta);
  EXPECT_EQ(same.cost, r.cost);
  Objective c(rosenbrock, Budget{600, 0, 0});
  const Result other = optimizer->Run(c, Seeded(8));
  EXPECT_NE(other.theta, r.theta);
}

TEST(Restarts, RestartLimitStallsAndTargetStops) {
  const testing::Rosenbrock rosenbrock;
  Objective a(rosenbrock, Budget{100000, 0, 0});
  const Result limited =
      MakeOptimizer("restarts", {{"max_restarts", "3"}, {"local.max_num_iterations", "2"}})->Run(a, RunContext{});
  EXPECT_EQ(limited.status, Status::kStalled);
  EXPECT_EQ(limited.backend_code, 3);
  Objective b(rosenbrock, Budget{100000, 0, rosenbrock.eps0()});
  const Result solved = MakeOptimizer("restarts", {})->Run(b, RunContext{});
  EXPECT_TRUE(solved.success);
  EXPECT_EQ(solved.status, Status::kTargetReached);
}

// Both draw their own seeded points: a start is refused before any evaluation.
TEST(Meta, TakeNoStart) {
  const testing::Rosenbrock rosenbrock;
  for (const char* name : {"restarts", "hybrid"}) {
    Objective objective(rosenbrock, Budget{500, 0, 0});
    RunContext run;
    run.start = std::vector<double>{0.5, 0.5};
    EXPECT_THROW(MakeOptimizer(name, {})->Run(objective, run), std::invalid_argument) << name;
    EXPECT_EQ(objective.cost(), 0) << name;
  }
}

TEST(Meta, NanProblemGivesAStatus) {
  const testing::NanProblem nan;
  for (const char* name : {"restarts", "hybrid"}) {
    Objective objective(nan, Budget{500, 0, nan.eps0()});
    const Result r = MakeOptimizer(name, {})->Run(objective, RunContext{});
    EXPECT_EQ(r.status, Status::kNumericalFailure) << name << ": " << r.message;
    EXPECT_LE(r.cost, 500 + MakeOptimizer(name, {})->MaxBatchCost(3));
  }
}

TEST(Meta, PrefixedOptionsPassThroughAndBadOnesAreRefused) {
  EXPECT_NE(MakeOptimizer("restarts", {{"local", "ceres.dogleg"}, {"local.function_tolerance", "1e-12"}}), nullptr);
  EXPECT_NE(MakeOptimizer("hybrid", {{"global.swarm_size", "20"}, {"local.max_num_iterations", "50"}}), nullptr);
  EXPECT_NE(OptionErrorOf("restarts", {{"no_such_option", "1"}}).find("no_such_option"), std::string::npos);
  EXPECT_NE(OptionErrorOf("hybrid", {{"no_such_option", "1"}}).find("no_such_option"), std::string::npos);
  EXPECT_NE(OptionErrorOf("restarts", {{"local.no_such_option", "1"}}).find("no_such_option"), std::string::npos);
  EXPECT_NE(OptionErrorOf("hybrid", {{"global.no_such_option", "1"}}).find("no_such_option"), std::string::npos);
  EXPECT_NE(OptionErrorOf("restarts", {{"global.swarm_size", "20"}}).find("global.swarm_size"), std::string::npos);
  EXPECT_NE(OptionErrorOf("restarts", {{"local", "pso"}}).find("local"), std::string::npos);       // not local
  EXPECT_NE(OptionErrorOf("restarts", {{"local", "restarts"}}).find("local"), std::string::npos);  // meta
  EXPECT_NE(OptionErrorOf("hybrid", {{"global", "no_such_method"}}).find("no_such_method"), std::string::npos);
  EXPECT_NE(OptionErrorOf("hybrid", {{"global_share", "1"}}).find("global_share"), std::string::npos);
}

TEST(Hybrid, GlobalPhaseGetsItsShareThenLocalPolishes) {
  const testing::Rosenbrock rosenbrock;
  const RecordingProblem recorded(rosenbrock);
  Objective objective(recorded, Budget{2000, 0, rosenbrock.eps0()});
  const auto optimizer = MakeOptimizer("hybrid", {{"global_share", "0.25"}, {"global.swarm_size", "10"}});
  const Result r = optimizer->Run(objective, Seeded(3));
  EXPECT_TRUE(r.success) << r.BriefReport();
  EXPECT_EQ(recorded.violations(), 0);
  // PSO evaluates one swarm per look at Stop(): the first 500 cost (+ one swarm) are value rollouts.
  EXPECT_GE(r.rollouts, 500);
  EXPECT_GT(r.derivative_rollouts, 0);
  EXPECT_NE(r.message.find("pso"), std::string::npos);
  EXPECT_NE(r.message.find("ceres.lm"), std::string::npos);
  Objective again(rosenbrock, Budget{2000, 0, rosenbrock.eps0()});
  EXPECT_EQ(optimizer->Run(again, Seeded(3)).theta, r.theta);
}

// Without a target nothing ends the polish early: after it converges the local method restarts
// from seeded points until the budget is spent.
TEST(Hybrid, SpendsTheWholeBudgetUnlessTheTargetIsReached) {
  const testing::Rosenbrock rosenbrock;
  Objective objective(rosenbrock, Budget{3000, 0, 0});
  const auto optimizer = MakeOptimizer("hybrid", {{"global_share", "0.25"}, {"global.swarm_size", "10"}});
  const Result r = optimizer->Run(objective, Seeded(4));
  EXPECT_EQ(r.status, Status::kBudgetExhausted) << r.message;
  EXPECT_GE(r.cost, 3000);
  EXPECT_LE(r.cost, 3000 + optimizer->MaxBatchCost(2));
  EXPECT_NE(r.message.find("restarts of ceres.lm"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace pendubench
