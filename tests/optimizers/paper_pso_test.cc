#include "optimizers/paper_pso.h"

#include <gtest/gtest.h>

#include <string>

#include "core/objective.h"
#include "core/parallel.h"
#include "optimizers/optimizer.h"
#include "tests/optimizers/recording_problem.h"
#include "tests/optimizers/test_problems.h"

namespace pendubench {
namespace {

using testing::RecordingProblem;
using testing::Rosenbrock;
using testing::ShiftedSphere;

Result RunPso(const Problem& f, const OptionMap& options, Budget budget, uint64_t seed, ThreadPool* pool = nullptr) {
  Objective objective(f, budget, pool);
  RunContext run;
  run.seed = seed;
  return MakeOptimizer("pso", options)->Run(objective, run);
}

TEST(PaperPso, ReachesTargetOnShiftedSphereWithPaperCoefficients) {
  const ShiftedSphere sphere({1.3, -0.7, 2.1, 0.4, -2.6}, 5.0);
  for (uint64_t seed : {1, 2, 3}) {
    const Result r = RunPso(sphere, {}, Budget{200000, 0, 1e-12}, seed);
    EXPECT_EQ(r.status, Status::kTargetReached) << "seed " << seed << ": " << r.message;
    EXPECT_LE(r.ft, 1e-12) << "seed " << seed;
    EXPECT_TRUE(r.success);
    EXPECT_EQ(r.verified.integrator, "sphere");  // verified by exact re-evaluation
    ASSERT_EQ(r.theta.size(), 5u);
    EXPECT_NEAR(r.theta[0], 1.3, 1e-5);
    EXPECT_NEAR(r.theta[4], -2.6, 1e-5);
  }
}

TEST(PaperPso, SolvesRosenbrock2D) {
  const Rosenbrock rosenbrock;
  for (uint64_t seed : {1, 2, 3}) {
    const Result r = RunPso(rosenbrock, {}, Budget{200000, 0, 1e-8}, seed);
    EXPECT_EQ(r.status, Status::kTargetReached) << "seed " << seed << ": " << r.message;
    EXPECT_LE(r.ft, 1e-8) << "seed " << seed;
    ASSERT_EQ(r.theta.size(), 2u);
    EXPECT_NEAR(r.theta[0], 1.0, 1e-3);
    EXPECT_NEAR(r.theta[1], 1.0, 2e-3);
  }
}

TEST(PaperPso, SameSeedSameSwarmHistoryForOneAndTwoThreads) {
  const Rosenbrock rosenbrock;
  for (const std::string boundary : {"clamp", "reflect", "redraw"}) {
    const OptionMap options{{"swarm_size", "13"}, {"boundary", boundary}};
    const RecordingProblem serial(rosenbrock), parallel(rosenbrock);
    ThreadPool one(1), two(2);
    const Result a = RunPso(serial, options, Budget{1300, 0, 0}, 7, &one);
    const Result b = RunPso(parallel, options, Budget{1300, 0, 0}, 7, &two);
    EXPECT_EQ(a.theta, b.theta) << boundary;  // bit for bit
    EXPECT_EQ(a.ft, b.ft) << boundary;
    EXPECT_EQ(a.rollouts, b.rollouts) << boundary;
    const auto ha = serial.SortedHistory(), hb = parallel.SortedHistory();
    ASSERT_EQ(ha.size(), 1300u) << boundary;
    EXPECT_TRUE(ha == hb) << boundary << ": the evaluated points differ";
    // A different seed gives a different history: the test above can fail.
    const RecordingProblem other(rosenbrock);
    RunPso(other, options, Budget{1300, 0, 0}, 8, &two);
    EXPECT_FALSE(other.SortedHistory() == ha) << boundary;
  }
}

TEST(PaperPso, BudgetExceededByLessThanOneSwarm) {
  const ShiftedSphere sphere({0.5, 0.5, 0.5}, 1.0);
  for (long budget : {1L, 39L, 40L, 41L, 1001L}) {
    const Result r = RunPso(sphere, {{"swarm_size", "40"}}, Budget{budget, 0, 0}, 3);
    EXPECT_EQ(r.status, Status::kBudgetExhausted) << budget;
    EXPECT_GE(r.rollouts, budget);
    EXPECT_LT(r.rollouts, budget + 40) << budget;
    EXPECT_EQ(r.rollouts % 40, 0) << "whole swarms only";
  }
}

TEST(PaperPso, GenerationLimitStops) {
  const ShiftedSphere sphere({0.5, 0.5}, 1.0);
  const Result r = RunPso(sphere, {{"swarm_size", "10"}, {"max_generations", "7"}}, Budget{0, 0, 0}, 3);
  EXPECT_EQ(r.status, Status::kStalled);
  EXPECT_EQ(r.rollouts, 70);
}

std::string OptionErrorOf(const OptionMap& options) {
  try {
    MakeOptimizer("pso", options);
  } catch (const OptionError& e) {
    return e.what();
  }
  return "";
}

TEST(PaperPso, RejectsBadOptionsNamingThem) {
  EXPECT_NE(OptionErrorOf({{"swarm_size", "1"}}).find("'swarm_size' must be >= 2"), std::string::npos);
  EXPECT_NE(OptionErrorOf({{"c1", "-0.1"}}).find("'c1'"), std::string::npos);
  EXPECT_NE(OptionErrorOf({{"c2", "-1"}}).find("'c2'"), std::string::npos);
  EXPECT_NE(OptionErrorOf({{"inertia", "-0.5"}}).find("'inertia'"), std::string::npos);
  EXPECT_NE(OptionErrorOf({{"velocity_limit", "-1"}}).find("'velocity_limit'"), std::string::npos);
  const std::string unknown = OptionErrorOf({{"swarmsize", "40"}});
  EXPECT_NE(unknown.find("unknown option 'swarmsize'"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("swarm_size"), std::string::npos) << "lists the allowed names: " << unknown;
  EXPECT_NE(OptionErrorOf({{"boundary", "wrap"}}).find("one of clamp, reflect, redraw"), std::string::npos);
  EXPECT_NE(OptionErrorOf({{"swarm_size", "forty"}}).find("expected an integer"), std::string::npos);
  EXPECT_EQ(OptionErrorOf({{"swarm_size", "2"}, {"c1", "0"}}), "");
}

}  // namespace
}  // namespace pendubench
