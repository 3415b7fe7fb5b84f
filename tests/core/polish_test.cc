// The reference polish (core/polish.h): Gauss-Newton on the reference's terminal conditions turns a
// near miss into a verified solution, charges what it spends, leaves a far point alone, and runs
// (the run contract's end polish: tests/optimizers/optimizer_test.cc).
#include "core/polish.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/objective.h"
#include "core/problem.h"
#include "tests/core/test_cases.h"

namespace pendubench {
namespace {

using testing::LoadNamedCase;
using testing::PaperThetaCaseA;

// A verified Case A solution (results/portfolio/cases, a portfolio run: verified ft 5.4e-14).
std::vector<double> CaseASolution() {
  return {5.174643288820498, 4.252862329674998,  -4.230066877727575, 6.180142010035199,
          5.486762655976863, 1.0897410498985098, 3.4209773746396577, 0.9254023040491292};
}

TEST(Polish, TurnsANearMissIntoAVerifiedSolutionAndChargesItsSteps) {
  const SteeringProblem& p = testing::CaseAProblem();
  std::vector<double> theta = CaseASolution();
  ASSERT_EQ(Judge(p.Verify(theta), p.eps0()), Verdict::kSuccess);
  theta[1] += 2e-3;  // A1 off by 2 mN m: the reference misses eps0, the point is within reach
  const TerminalReport miss = p.Verify(theta);
  ASSERT_EQ(Judge(miss, p.eps0()), Verdict::kFailure);
  Objective obj(p, Budget{0, 0, p.eps0()});
  const PolishOutcome out = PolishOnReference(obj, theta, miss);
  EXPECT_TRUE(out.tried);
  EXPECT_TRUE(out.success);
  EXPECT_EQ(Judge(out.report, p.eps0()), Verdict::kSuccess);
  EXPECT_EQ(out.report.ft, p.Verify(out.theta).ft);  // the report is the point's own verification
  EXPECT_GE(out.steps, 1);
  EXPECT_LE(out.steps, polish::kMaxSteps);
  // Every Jacobian at n + 1 rollouts, every verification at kReferenceSolveCost.
  EXPECT_EQ(out.cost, out.jacobians * 9 + out.verifications * Objective::kReferenceSolveCost);
  EXPECT_EQ(obj.cost(), out.cost);
  EXPECT_EQ(obj.derivative_rollouts(), out.jacobians);
  const Bounds box = p.bounds();
  for (size_t j = 0; j < out.theta.size(); ++j) {
    EXPECT_GE(out.theta[j], box.lower[j]);
    EXPECT_LE(out.theta[j], box.upper[j]);
  }
}

TEST(Polish, LeavesAPointOutOfReachAlone) {
  const SteeringProblem& p = testing::CaseAProblem();
  std::vector<double> theta = PaperThetaCaseA();
  theta[0] = 3.0;  // the printed solution at another frequency: far from the target
  const TerminalReport far = p.Verify(theta);
  double norm2 = 0;
  for (double e : far.err_q) norm2 += e * e;
  for (double v : far.dq) norm2 += v * v;
  ASSERT_GT(std::sqrt(norm2), polish::kReach);
  Objective obj(p, Budget{0, 0, p.eps0()});
  const PolishOutcome out = PolishOnReference(obj, theta, far);
  EXPECT_FALSE(out.tried);
  EXPECT_EQ(out.cost, 0);
  EXPECT_EQ(out.theta, theta);
}

}  // namespace
}  // namespace pendubench
