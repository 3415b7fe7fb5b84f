// The Objective: the one counted door. Counts, budget, best point, trace, batches, the phase cap
// and the multiple-shooting segments (charged as the documented rollout equivalents).
#include "core/objective.h"

#include <gtest/gtest.h>

#include <vector>

#include "core/problem.h"
#include "tests/core/test_cases.h"
#include "tests/optimizers/test_problems.h"

namespace pendubench {
namespace {

using testing::LoadNamedCase;
using testing::PaperThetaCaseA;

TEST(Objective, CountsBudgetBestAndTrace) {
  const SteeringProblem p(LoadNamedCase("case_a"));
  Objective obj(p, Budget{10, 0, 1e-10});
  std::vector<double> theta = PaperThetaCaseA();
  const double f0 = obj.Evaluate(theta);
  EXPECT_EQ(obj.rollouts(), 1);
  EXPECT_EQ(obj.best_ft(), f0);
  double r[4], jac[32];
  theta[1] += 0.5;
  obj.Jacobian(theta, r, jac);
  EXPECT_EQ(obj.derivative_rollouts(), 1);
  EXPECT_EQ(obj.cost(), 1 + 9);  // a Jacobian costs n + 1
  EXPECT_TRUE(obj.Stop());
  EXPECT_EQ(obj.stop_reason(), StopReason::kCostExhausted);
  EXPECT_EQ(obj.best_theta(), PaperThetaCaseA());  // the worse point did not replace it
  ASSERT_FALSE(obj.trace().empty());
  EXPECT_EQ(obj.trace().front().ft, f0);
}

TEST(Objective, BatchResultsIndependentOfThreadCount) {
  const SteeringProblem p(LoadNamedCase("case_a"));
  std::vector<std::vector<double>> pts;
  for (int k = 0; k < 37; ++k) {
    std::vector<double> t = PaperThetaCaseA();
    t[0] += 0.01 * k;
    t[2] -= 0.02 * k;
    pts.push_back(t);
  }
  std::vector<double> f1(pts.size()), f2(pts.size());
  ThreadPool pool(2);
  Objective serial(p, Budget{}), parallel(p, Budget{}, &pool);
  serial.EvaluateBatch(pts, f1);
  parallel.EvaluateBatch(pts, f2);
  EXPECT_EQ(f1, f2);
  EXPECT_EQ(serial.best_theta(), parallel.best_theta());
  EXPECT_EQ(serial.trace().size(), parallel.trace().size());
}

TEST(Objective, TraceStaysBoundedOverManyImprovements) {
  const SteeringProblem p(LoadNamedCase("case_a"));
  Objective obj(p, Budget{});
  // Feed a long sequence of slowly improving points: the trace keeps only >= 10% improvements.
  std::vector<double> theta = PaperThetaCaseA();
  for (int k = 0; k < 3000; ++k) {
    theta[4] = 0.5 - 0.5 * k / 3000.0;  // A4 towards the printed 0
    obj.Evaluate(theta);
  }
  EXPECT_LT(obj.trace().size(), 200u);
  EXPECT_LE(obj.trace().size(), Objective::kMaxTrace);
}

TEST(Objective, PhaseCostLimitCapsStopAndClears) {
  const testing::ShiftedSphere sphere(3);
  Objective objective(sphere, Budget{1000, 0, 0});
  objective.set_phase_cost_limit(100);
  const std::vector<double> x{1, 1, 1};
  while (!objective.Stop()) objective.Evaluate(x);
  EXPECT_EQ(objective.cost(), 100);
  EXPECT_EQ(objective.stop_reason(), StopReason::kCostExhausted);
  EXPECT_EQ(objective.remaining_cost(), 0);
  objective.set_phase_cost_limit(0);
  EXPECT_FALSE(objective.Stop());
  EXPECT_EQ(objective.remaining_cost(), 900);
}

// A chain of segments over one period is one rollout; with Jacobians one derivative rollout plus
// one rollout per state component; neither records a point. The chained ends match the segments
// evaluated from the chain's own boundary states.
TEST(Objective, SegmentsAreCountedAsOneRolloutPerPeriod) {
  const SteeringProblem p(LoadNamedCase("case_a"));
  const std::vector<double> theta = PaperThetaCaseA();
  const int steps = p.segments()->steps(), n = p.num_parameters();
  const std::vector<int> cuts{0, steps / 4, steps / 2, steps};
  Objective obj(p, Budget{});
  std::vector<double> chained(3 * 4);
  ASSERT_TRUE(obj.ChainSegments(theta, cuts, chained));
  EXPECT_EQ(obj.rollouts(), 1);
  EXPECT_FALSE(obj.has_best());
  std::vector<double> starts = p.segments()->initial_state();
  starts.insert(starts.end(), chained.begin(), chained.begin() + 8);
  std::vector<double> ends(3 * 4), jac(3 * 4 * (n + 4));
  ASSERT_TRUE(obj.Segments(theta, starts, cuts, ends, {}));
  EXPECT_EQ(ends, chained);
  EXPECT_EQ(obj.rollouts(), 2);
  ASSERT_TRUE(obj.Segments(theta, starts, cuts, ends, jac));
  EXPECT_EQ(obj.derivative_rollouts(), 1);
  EXPECT_EQ(obj.rollouts(), 2 + 4);
  EXPECT_EQ(obj.cost(), 6 + (n + 1));
  EXPECT_FALSE(obj.has_best());
  const std::vector<int> partial{0, steps / 2};
  EXPECT_THROW(obj.ChainSegments(theta, partial, std::span<double>(chained).first(4)), std::invalid_argument);
  const testing::ShiftedSphere sphere(3);
  Objective none(sphere, Budget{});
  EXPECT_THROW(none.ChainSegments({}, cuts, chained), std::logic_error);
}

}  // namespace
}  // namespace pendubench
