// portfolio: its start sequence, leaving the low-energy basin, determinism, its methods' turns and
// arms, and its options. The conformance suite covers it like every registered optimizer.
#include "optimizers/portfolio.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

#include "core/objective.h"
#include "core/problem.h"
#include "tests/core/test_cases.h"
#include "tests/optimizers/test_problems.h"

namespace pendubench {
namespace {

TEST(Portfolio, StartsFillTheBoxAndKeepAmplitudesAwayFromZero) {
  const Portfolio portfolio{PortfolioOptions{}};
  const Bounds box = testing::CaseAProblem().bounds();
  const std::vector<std::string> names = testing::CaseAProblem().parameter_names();
  std::set<std::vector<double>> seen;
  int long_period = 0, below_6 = 0;
  for (long k = 0; k < 64; ++k) {
    const std::vector<double> x = portfolio.Start(testing::CaseAProblem(), 7, k);
    ASSERT_EQ(x.size(), box.lower.size());
    for (size_t j = 0; j < x.size(); ++j) {
      EXPECT_GE(x[j], box.lower[j]) << names[j];
      EXPECT_LE(x[j], box.upper[j]) << names[j];
      if (names[j][0] == 'A') {
        EXPECT_GE(std::abs(x[j]), 0.2 * 10 - 1e-12) << names[j] << " start " << k;
      }
    }
    long_period += 2 * M_PI / x[0] > 0.6 * M_PI;  // the middle of the periods [0.2 pi, pi] s
    below_6 += x[0] < 6;
    seen.insert(x);
  }
  EXPECT_EQ(seen.size(), 64u);
  EXPECT_GE(long_period, 24);  // uniform in the period: a Halton sequence halves its range evenly (32)
  EXPECT_LE(long_period, 40);
  EXPECT_GE(below_6, 46);  // w below 6 for 5 in 6 of the periods (53)
  PortfolioOptions by_w;
  by_w.frequency = "w";
  int low_w = 0;
  for (long k = 0; k < 64; ++k) low_w += Portfolio(by_w).Start(testing::CaseAProblem(), 7, k)[0] < 6;
  EXPECT_GE(low_w, 24);  // uniform in w: half of [2, 10] below 6 (32)
  EXPECT_LE(low_w, 40);
  EXPECT_NE(portfolio.Start(testing::CaseAProblem(), 7, 0),
            portfolio.Start(testing::CaseAProblem(), 8, 0));  // the seed rotates it
}

// An attempt starts from the candidate of least |c|^2 (the terminal conditions) among its `screen`,
// evaluated through the objective; attempt 0's first candidate is the run's start, and screen = 1 is
// the sequence itself.
TEST(Portfolio, ScreensTheCandidatesOfEachAttempt) {
  const SteeringProblem& problem = testing::CaseAProblem();
  PortfolioOptions options;
  options.screen = 8;
  const Portfolio portfolio(options);
  RunContext run;
  run.seed = 9;
  run.start = portfolio.Start(problem, 3, 0);  // any point of the box
  for (long attempt = 0; attempt < 3; ++attempt) {
    Objective objective(problem, Budget{1000, 0, 0});
    const std::vector<double> chosen = portfolio.AttemptStart(objective, run, attempt);
    EXPECT_EQ(objective.rollouts(), 8);
    double least = std::numeric_limits<double>::infinity(), least_ft = least;
    std::vector<double> expected, c(problem.num_constraints());
    for (long j = attempt * 8; j < (attempt + 1) * 8; ++j) {
      const std::vector<double> x = j == 0 ? *run.start : portfolio.Start(problem, run.seed, j - 1);
      double ft = 0, sum = 0;
      ASSERT_TRUE(problem.Constraints(x, c, &ft));
      for (double v : c) sum += v * v;
      if (sum < least) {
        least = sum;
        expected = x;
      }
      least_ft = std::min(least_ft, ft);
    }
    EXPECT_EQ(chosen, expected) << "attempt " << attempt;
    EXPECT_EQ(objective.best_ft(), least_ft);  // every candidate is recorded
  }
  options.screen = 1;
  const Portfolio unscreened(options);
  Objective objective(problem, Budget{1000, 0, 0});
  EXPECT_EQ(unscreened.AttemptStart(objective, run, 0), *run.start);
  EXPECT_EQ(unscreened.AttemptStart(objective, run, 4), unscreened.Start(problem, run.seed, 3));
  EXPECT_EQ(objective.rollouts(), 0);                // nothing to screen
  Objective almost_spent(problem, Budget{5, 0, 0});  // never past the budget: 5 candidates of 8
  portfolio.AttemptStart(almost_spent, run, 0);
  EXPECT_EQ(almost_spent.rollouts(), 5);
}

// From a start in the low-energy basin (w on its lower bound, amplitudes near zero), where a local
// least-squares method on the fitness stops at a point that is not a solution (ceres.lm: verified ft
// about 3e-4), the portfolio's constrained solves leave it and reach eps0.
TEST(Portfolio, LeavesTheLowEnergyBasinOnCaseA) {
  const Bounds box = testing::CaseAProblem().bounds();
  std::vector<double> basin = box.lower;
  for (size_t j = 1; j <= 4; ++j) basin[j] = 0.01 * j;
  for (size_t j = 5; j < basin.size(); ++j) basin[j] = 1.0;
  RunContext run;
  run.start = basin;
  {
    Objective alone(testing::CaseAProblem(), Budget{3000, 0, testing::CaseAProblem().eps0()});
    const Result r = MakeOptimizer("ceres.lm", {})->Run(alone, run);
    ASSERT_FALSE(r.success) << "the basin start is not a basin for this method: " << r.BriefReport();
    EXPECT_EQ(r.status, Status::kLocalMinimum) << r.message;
  }
  Objective objective(testing::CaseAProblem(), Budget{8000, 0, testing::CaseAProblem().eps0()});
  const Result r = MakeOptimizer("portfolio", {})->Run(objective, run);
  EXPECT_TRUE(r.success) << r.BriefReport();
  EXPECT_EQ(r.status, Status::kTargetReached) << r.message;
  EXPECT_LE(r.cost, 8000);
}

TEST(Portfolio, SameSeedSameRunOnOneAndTwoThreads) {
  auto solve = [](ThreadPool* pool) {
    Objective objective(testing::CaseAProblem(), Budget{4000, 0, testing::CaseAProblem().eps0()}, pool);
    RunContext run;
    run.seed = 11;
    return MakeOptimizer("portfolio", {})->Run(objective, run);
  };
  const Result a = solve(nullptr);
  ThreadPool pool(2);
  const Result b = solve(&pool);
  EXPECT_EQ(a.theta, b.theta);
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
}

// Scaled for the arm: 2 segments per joint (4 on the Pendubot, as ipopt.multiple_shooting's own
// default, 6 and 8 on three and four links); on a chain only the methods with segments take part.
TEST(Portfolio, ScalesItsSolvesWithTheArm) {
  const Portfolio portfolio{PortfolioOptions{}};
  EXPECT_EQ(portfolio.SegmentsFor(2), 4);
  EXPECT_EQ(portfolio.SegmentsFor(3), 6);
  EXPECT_EQ(portfolio.SegmentsFor(4), 8);
  const SteeringProblem chain(testing::LoadNamedCase("three_link_passive_middle"));
  Objective objective(chain, Budget{20000, 0, chain.eps0()});
  RunContext run;
  run.seed = 3;
  const Result r = MakeOptimizer("portfolio", {})->Run(objective, run);
  EXPECT_NE(r.message.find("(0 nlopt.ld_slsqp.eq, 0 ceres.lm.multiple_shooting"), std::string::npos)
      << r.message;  // Pendubot only
  EXPECT_TRUE(r.success) << r.BriefReport();
  // With the least-squares method allowed on three joints, it takes its turns there too.
  Objective again(chain, Budget{20000, 0, chain.eps0()});
  const Result s = MakeOptimizer("portfolio", {{"ceres.lm.multiple_shooting.joints", "-3"}})->Run(again, run);
  EXPECT_EQ(s.message.find(", 0 ceres.lm.multiple_shooting"), std::string::npos) << s.message;
}

// The default's turns on the Pendubot, in a cycle of seven: SLSQP four times, Levenberg-Marquardt
// twice, Ipopt; a method that does not take part on the arm (METHOD.joints) has no turn.
TEST(Portfolio, TakesTurnsInTheDefaultOrder) {
  Objective objective(testing::CaseAProblem(), Budget{12000, 0, 0});  // no target: the budget ends it
  RunContext run;
  run.seed = 5;
  const Result r = MakeOptimizer("portfolio", {})->Run(objective, run);
  long total = 0, slsqp = 0, lm = 0, ipopt = 0;
  ASSERT_EQ(
      std::sscanf(r.message.c_str(), "%ld attempts (%ld nlopt.ld_slsqp.eq, %ld ceres.lm.multiple_shooting, %ld ipopt",
                  &total, &slsqp, &lm, &ipopt),
      4)
      << r.message;
  EXPECT_GE(total, 7) << r.message;  // one whole cycle
  EXPECT_EQ(slsqp + lm + ipopt, total) << r.message;
  EXPECT_EQ(slsqp, 4 * (total / 7) + std::min(total % 7, 4L)) << r.message;  // attempts 1-4, 8-11, ...
  EXPECT_EQ(ipopt, total / 7) << r.message;                                  // attempts 7, 14, ...
  EXPECT_EQ(lm, total - slsqp - ipopt) << r.message;
  Objective alone(testing::CaseAProblem(), Budget{3000, 0, 0});
  const Result s = MakeOptimizer("portfolio", {{"ceres.lm.multiple_shooting.joints", "3-"}})->Run(alone, run);
  EXPECT_NE(s.message.find(", 0 ceres.lm.multiple_shooting"), std::string::npos) << s.message;
}

// A problem that offers no shooting segments is not an arm: METHOD.joints does not apply, and the
// default's single-shooting method takes it alone; multiple-shooting methods alone refuse it, with a
// message that says what takes it.
TEST(Portfolio, TakesAProblemWithoutSegments) {
  const testing::ShiftedSphere sphere(4);
  const Budget budget{20000, 0, sphere.eps0()};
  Objective objective(sphere, budget);
  const Result r = MakeOptimizer("portfolio", {})->Run(objective, RunContext{});
  EXPECT_TRUE(r.success) << r.BriefReport();
  EXPECT_NE(r.message.find(" nlopt.ld_slsqp.eq, 0 ceres.lm.multiple_shooting, 0 ipopt.multiple_shooting"),
            std::string::npos)
      << r.message;
  try {
    MakeOptimizer("portfolio", {{"methods", "ceres.lm.multiple_shooting,ipopt.multiple_shooting"}})
        ->CheckSetup(sphere, budget);
    ADD_FAILURE() << "multiple-shooting methods alone took a problem without segments";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("nlopt.ld_slsqp.eq"), std::string::npos) << e.what();
  }
}

TEST(Portfolio, RefusesBadOptions) {
  EXPECT_THROW(MakeOptimizer("portfolio", {{"methods", "pso"}}), OptionError);        // takes no start
  EXPECT_THROW(MakeOptimizer("portfolio", {{"methods", "portfolio"}}), OptionError);  // a meta
  EXPECT_THROW(MakeOptimizer("portfolio", {{"amplitude_floor", "1"}}), OptionError);
  EXPECT_THROW(MakeOptimizer("portfolio", {{"attempt_cost", "0"}}), OptionError);
  EXPECT_THROW(MakeOptimizer("portfolio", {{"segments", "0"}}), OptionError);
  EXPECT_THROW(MakeOptimizer("portfolio", {{"screen", "0"}}), OptionError);
  EXPECT_THROW(MakeOptimizer("portfolio", {{"screen", "5000"}}), OptionError);
  EXPECT_THROW(MakeOptimizer("portfolio", {{"screen", "1.5"}}), OptionError);
  EXPECT_THROW(MakeOptimizer("portfolio", {{"frequency", "log"}}), OptionError);
  for (const char* joints : {"0", "", "-", "3-2", "a", "-0", "2-x"})
    EXPECT_THROW(MakeOptimizer("portfolio", {{"ipopt.multiple_shooting.joints", joints}}), OptionError) << joints;
  for (const char* joints : {"2", "-2", "3-", "2-4"})
    EXPECT_NO_THROW(MakeOptimizer("portfolio", {{"ipopt.multiple_shooting.joints", joints}})) << joints;
  EXPECT_THROW(MakeOptimizer("portfolio", {{"ipopt.multiple_shooting.turns", "0"}}), OptionError);
  EXPECT_THROW(MakeOptimizer("portfolio", {{"ipopt.multiple_shooting.turns", "2.5"}}), OptionError);
  EXPECT_THROW(MakeOptimizer("portfolio", {{"ipopt.multiple_shooting.attempt_cost", "0.5"}}), OptionError);
  EXPECT_THROW(MakeOptimizer("portfolio", {{"ipopt.multiple_shooting.attempt_cost", "x"}}), OptionError);
  EXPECT_THROW(MakeOptimizer("portfolio", {{"ipopt.multiple_shooting.bogus", "1"}}), OptionError);  // its own table
  EXPECT_THROW(MakeOptimizer("portfolio", {{"ceres.lm.max_iterations", "9"}}), OptionError);        // not in methods
  EXPECT_NO_THROW(MakeOptimizer("portfolio", {{"ipopt.multiple_shooting.segments", "6"}}));
  Objective unbounded(testing::CaseAProblem(), Budget{0, 0, testing::CaseAProblem().eps0()});
  EXPECT_THROW(MakeOptimizer("portfolio", {})->Run(unbounded, RunContext{}), OptionError);
}

}  // namespace
}  // namespace pendubench
