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

// |x|^2 on [-1, 1]^2 whose reference adds `bias` to ft right of x0 = 0: a fast figure there is
// rejected, as the fast integrator's is where it is least accurate.
class BiasedReference final : public testing::LeastSquaresTestProblem {
 public:
  explicit BiasedReference(double bias)
      : LeastSquaresTestProblem("biased", {-1, -1}, {1, 1}, {0, 0}, 1e-6), bias_(bias) {}
  int num_residuals() const override { return 2; }
  bool Residuals(std::span<const double> x, std::span<double> r) const override {
    r[0] = x[0], r[1] = x[1];
    return Finite(x);
  }
  TerminalReport Verify(std::span<const double> x) const override {
    ++verifications;
    TerminalReport rep = Evaluate(x);
    if (x[0] > 0) rep.ft += bias_;
    return rep;
  }
  mutable int verifications = 0;

 private:
  void ResidualJacobian(std::span<const double>, std::span<double> j) const override {
    j[0] = 1, j[1] = 0, j[2] = 0, j[3] = 1;
  }
  double bias_;
};

TEST(Objective, TargetStopNeedsTheReferencesConfirmation) {
  const BiasedReference p(1e-3);
  Objective obj(p, Budget{0, 0, 1e-6});
  const std::vector<double> rejected = {1e-4, 0};  // fast 1e-8, reference 1e-3
  obj.Evaluate(rejected);
  EXPECT_EQ(p.verifications, 1);
  EXPECT_FALSE(obj.Stop());
  EXPECT_EQ(obj.rejected_targets(), 1);
  ASSERT_NE(obj.checked_report(rejected), nullptr);
  EXPECT_GT(obj.checked_report(rejected)->ft, 1e-6);
  obj.Evaluate(std::vector<double>{-5e-5, 0});  // fast 2.5e-9: better, but not a decade below 1e-8
  EXPECT_EQ(p.verifications, 1);
  EXPECT_FALSE(obj.Stop());
  const std::vector<double> accepted = {-5e-6, 0};  // fast 2.5e-11, reference agrees
  obj.Evaluate(accepted);
  EXPECT_EQ(p.verifications, 2);
  EXPECT_TRUE(obj.Stop());
  EXPECT_EQ(obj.stop_reason(), StopReason::kTargetReached);
  EXPECT_EQ(obj.rejected_targets(), 1);
  EXPECT_EQ(obj.checked_report(rejected), nullptr);  // only the last check is kept
  ASSERT_NE(obj.checked_report(accepted), nullptr);
  EXPECT_DOUBLE_EQ(obj.checked_report(accepted)->ft, 2.5e-11);

  // Off: the fast figure alone stops the run, without a verification.
  const BiasedReference q(1e-3);
  Budget plain{0, 0, 1e-6};
  plain.confirm_target = false;
  Objective unchecked(q, plain);
  unchecked.Evaluate(rejected);
  EXPECT_TRUE(unchecked.Stop());
  EXPECT_EQ(q.verifications, 0);
}

TEST(Objective, TargetChecksAreCappedPerRun) {
  const BiasedReference p(1.0);  // rejects every point right of 0
  Objective obj(p, Budget{0, 0, 1e-6});
  for (double x = 1e-4; x > 1e-30; x *= 0.1) obj.Evaluate(std::vector<double>{x, 0});
  EXPECT_EQ(p.verifications, Objective::kMaxTargetChecks);
  EXPECT_EQ(obj.target_checks(), Objective::kMaxTargetChecks);
  EXPECT_FALSE(obj.Stop());
}

}  // namespace
}  // namespace pendubench

namespace pendubench {
namespace {

// After a refinement (a false target of a coarse model), segment boundaries a method set up on the
// coarse grid are scaled to the fine one: the chain of segments is the fine rollout, charged at its
// weight; boundaries of a grid the run never had are still refused.
TEST(Objective, SegmentsSetUpBeforeARefinementRunOnTheFinerGrid) {
  const SteeringProblem p = testing::CoarseCaseA();  // a false target at 10 steps
  const std::vector<double> theta = PaperThetaCaseA();
  const double ft = p.Fitness(theta);
  ASSERT_GT(p.Verify(theta).ft, ft * (1 + 1e-9));
  Objective obj(p, Budget{0, 0, ft * (1 + 1e-9)});
  obj.Evaluate(theta);  // a false target: the run moves to 20 steps
  ASSERT_EQ(obj.refinements(), 1);
  const auto& fine = static_cast<const SteeringProblem&>(obj.problem());
  const std::vector<int> coarse_cuts{0, 5, 10}, fine_cuts{0, 10, 20};
  std::vector<double> a(2 * 4), b(2 * 4);
  ASSERT_TRUE(obj.ChainSegments(theta, coarse_cuts, a));
  ASSERT_TRUE(obj.ChainSegments(theta, fine_cuts, b));
  EXPECT_EQ(a, b);
  EXPECT_EQ(std::vector<double>(a.begin() + 4, a.end()), testing::TerminalOf(fine, theta));
  const std::vector<int> never{0, 2, 4};
  EXPECT_THROW(obj.ChainSegments(theta, never, a), std::invalid_argument);
}

}  // namespace
}  // namespace pendubench
