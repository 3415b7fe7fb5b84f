#include "core/problem.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/objective.h"
#include "tests/core/jacobian_check.h"
#include "tests/core/test_cases.h"

namespace pendubench {
namespace {

using testing::LoadNamedCase;
using testing::PaperThetaCaseA;

Case WithSteps(Case c, int steps) {
  c.integrator.steps = steps;
  return c;
}

using testing::MaxDiff;
using testing::StateOf;
using testing::TerminalOf;
using testing::TwoLinkRollout;

TEST(SteeringProblem, PrintedCaseASolutionLandsNearTargetOnlyWithJointInertia) {
  const SteeringProblem joint(LoadNamedCase("case_a"));
  const TerminalReport r = joint.Verify(PaperThetaCaseA());
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_LT(r.max_angle_error(), 0.05);
  EXPECT_NEAR(r.tf_s, 2 * M_PI / 4.57, 1e-12);

  Case com = LoadNamedCase("case_a");
  com.model = ChainFromLumped({1.583, 0.583, 0.5, 1.0, 1.0});
  const TerminalReport m = SteeringProblem(com).Verify(PaperThetaCaseA());
  ASSERT_TRUE(m.ok) << m.message;
  EXPECT_GT(m.max_angle_error(), 0.1);
}

TEST(SteeringProblem, DefaultStepsMeetReferenceTo1e8OnCaseA) {
  const SteeringProblem p(LoadNamedCase("case_a"));
  const std::vector<double> fast = TerminalOf(p, PaperThetaCaseA());
  const TerminalReport ref = p.Verify(PaperThetaCaseA());
  ASSERT_TRUE(ref.ok);
  EXPECT_LE(MaxDiff(fast, StateOf(ref)), 1e-8);
}

TEST(SteeringProblem, Rk4ConvergesAtFourthOrder) {
  const Case c = LoadNamedCase("case_a");
  const SteeringProblem p(c);
  const TerminalReport ref = p.Verify(PaperThetaCaseA());
  double err[3];
  const int steps[3] = {50, 100, 200};
  for (int k = 0; k < 3; ++k) err[k] = MaxDiff(TwoLinkRollout<Rk4Scheme>(c, steps[k], PaperThetaCaseA()), StateOf(ref));
  for (int k = 0; k < 2; ++k) {
    const double order = std::log2(err[k] / err[k + 1]);
    EXPECT_GT(order, 3.6) << "steps " << steps[k];
    EXPECT_LT(order, 4.4) << "steps " << steps[k];
  }
}

// RK6 (kept for the work-precision study) by self-convergence.
TEST(SteeringProblem, Rk6ConvergesAtSixthOrder) {
  const Case c = LoadNamedCase("case_a");
  std::vector<double> x[3];
  const int steps[3] = {60, 120, 240};
  for (int k = 0; k < 3; ++k) x[k] = TwoLinkRollout<Rk6Scheme>(c, steps[k], PaperThetaCaseA());
  const double order = std::log2(MaxDiff(x[0], x[1]) / MaxDiff(x[1], x[2]));
  EXPECT_GT(order, 5.5);
  EXPECT_LT(order, 6.7);
}

// A grid built for another scheme is refused, not silently misread.
TEST(SteeringProblem, RolloutRejectsAGridOfAnotherScheme) {
  const Case c = LoadNamedCase("case_a");
  const std::vector<double> theta = PaperThetaCaseA();
  const TimeGrid rk4(50, c.layout.harmonics());
  EXPECT_THROW(
      ChainRolloutSteps<Dop853Scheme>(ChainModel<2>(c.model), rk4, c.layout.ExpandJoints(theta.data()),
                                      testing::StartState<2>(c), 0, 50, [](int, double, const auto&, const auto&) {}),
      std::invalid_argument);
}

// The default scheme by self-convergence (its error at 80 steps is below the reference's own).
TEST(SteeringProblem, DefaultSchemeConvergesAtEighthOrder) {
  const Case c = LoadNamedCase("case_a");
  std::vector<double> x[3];
  const int steps[3] = {40, 80, 160};
  for (int k = 0; k < 3; ++k) x[k] = TerminalOf(SteeringProblem(WithSteps(c, steps[k])), PaperThetaCaseA());
  const double order = std::log2(MaxDiff(x[0], x[1]) / MaxDiff(x[1], x[2]));
  EXPECT_GT(order, 7.5);
  EXPECT_LT(order, 9.5);
}

// The default step count stays accurate on Case B too (at a point inside its bounds).
TEST(SteeringProblem, DefaultStepsMeetReferenceTo1e8OnCaseB) {
  const SteeringProblem p(LoadNamedCase("case_b"));
  const std::vector<double> theta{4.4, 3.5, 4.0, 3.0, 0.4, 4.0, 2.5, 5.5};
  const std::vector<double> fast = TerminalOf(p, theta);
  const TerminalReport ref = p.Verify(theta);
  ASSERT_TRUE(ref.ok);
  EXPECT_LE(MaxDiff(fast, StateOf(ref)), 1e-8);
}

TEST(SteeringProblem, ResidualSquaredNormIsTheFitness) {
  const SteeringProblem p(LoadNamedCase("case_b"));
  const std::vector<double> theta{3.0, 1.0, -2.0, 0.5, 0.3, 1.0, 2.0, 3.0};
  double r[4];
  ASSERT_TRUE(p.Residuals(theta, r));
  const double ft = p.Fitness(theta);
  EXPECT_NEAR(r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3], ft, 1e-13 * ft);
}

TEST(SteeringProblem, JetAndDoublePathsGiveIdenticalValues) {
  const SteeringProblem p(LoadNamedCase("case_a"));
  const std::vector<double> theta = PaperThetaCaseA();
  double r[4], rj[4], jac[4 * 8], c[4], cj[4], cjac[4 * 8];
  ASSERT_TRUE(p.Residuals(theta, r));
  ASSERT_TRUE(p.Jacobian(theta, rj, jac));
  ASSERT_TRUE(p.Constraints(theta, c, nullptr));
  ASSERT_TRUE(p.ConstraintJacobian(theta, cj, cjac, nullptr));
  // The same arithmetic up to rounding (ceres::Jet divides by multiplying with the reciprocal):
  // The default steps accumulate about 1e-15 on angles of order 1, far below the 1e-8 integrator error.
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(r[i], rj[i], 1e-13);
    EXPECT_NEAR(c[i], cj[i], 1e-13);
  }
}

TEST(SteeringProblem, JacobiansMatchCentralDifferences) {
  for (const char* name : {"case_a", "case_b"})
    testing::ExpectJacobiansMatchCentralDifferences(SteeringProblem(LoadNamedCase(name)),
                                                    {4.4, 3.5, 4.0, 3.0, 0.4, 4.0, 2.5, 5.5}, name);
}

TEST(SteeringProblem, NonFiniteOrDivergingInputGivesDefinedFailure) {
  const SteeringProblem p(LoadNamedCase("case_a"));
  std::vector<double> theta = PaperThetaCaseA();
  theta[1] = std::nan("");
  EXPECT_EQ(p.Fitness(theta), SteeringProblem::kFailureFitness);
  double r[4], jac[32];
  EXPECT_FALSE(p.Residuals(theta, r));
  EXPECT_FALSE(p.Jacobian(theta, r, jac));
  EXPECT_FALSE(p.Verify(theta).ok);
  theta = PaperThetaCaseA();
  theta[0] = -1;  // w <= 0: tf would be negative
  EXPECT_EQ(p.Fitness(theta), SteeringProblem::kFailureFitness);
  theta = PaperThetaCaseA();
  theta[0] = 1e-300;  // tf astronomically long: the rollout overflows
  const double f = p.Fitness(theta);
  EXPECT_TRUE(std::isfinite(f));
  EXPECT_LE(f, SteeringProblem::kFailureFitness);
}

// The fast integrator's trust check: small where the fast figure agrees with CVODES, above the
// tolerance at the box corner where it does not (issue: q = (19.709, 0.982) fast against
// (20.418, 0.118) by the reference).
TEST(SteeringProblem, FastErrorFlagsWhereTheFastIntegratorIsWrong) {
  const SteeringProblem p(LoadNamedCase("case_a"));
  const std::vector<double> printed = PaperThetaCaseA();
  const double e_printed = p.FastError(printed);
  EXPECT_LT(e_printed, 1e-9);
  EXPECT_LT(MaxDiff(TerminalOf(p, printed), StateOf(p.Verify(printed))), 1e-8);  // the fast figure is right there
  const std::vector<double> corner = {2, 10, 10, 10, 10, 2 * M_PI, 2 * M_PI, 2 * M_PI};
  const double e_corner = p.FastError(corner);
  EXPECT_GT(e_corner, SteeringProblem::kFastErrorTolerance);
  EXPECT_GT(MaxDiff(TerminalOf(p, corner), StateOf(p.Verify(corner))), 0.1);  // it is wrong there
  // More steps make the corner trustworthy: the check follows the error, not the point.
  const SteeringProblem fine(WithSteps(LoadNamedCase("case_a"), 2000));
  EXPECT_LT(fine.FastError(corner), SteeringProblem::kFastErrorTolerance);
  EXPECT_EQ(p.FastError(std::vector<double>{std::nan(""), 1, 1, 1, 1, 1, 1, 1}), INFINITY);
}

// The same check on every chain: at an interior point the fast state agrees with CVODES and the
// check says so; at the box corner (w lowest, every amplitude and phase highest: the longest,
// strongest motion) it is far off, and the check says so too (infinite where the rollout diverges).
TEST(SteeringProblem, FastErrorFlagsWhereTheFastIntegratorIsWrongOnEveryChain) {
  for (const char* name : {"three_link_passive_last", "three_link_passive_middle", "three_link_passive_first",
                           "four_link_passive_third"}) {
    const SteeringProblem p(LoadNamedCase(name));
    const Bounds b = p.bounds();
    std::vector<double> interior(b.lower.size()), corner(b.upper);
    corner[0] = b.lower[0];
    for (size_t j = 0; j < interior.size(); ++j)
      interior[j] = b.lower[j] + (b.upper[j] - b.lower[j]) * (0.5 + 0.15 * std::sin(1.7 * double(j)));
    EXPECT_LT(p.FastError(interior), 1e-9) << name;
    EXPECT_LT(MaxDiff(TerminalOf(p, interior), StateOf(p.Verify(interior))), 1e-8) << name;
    const double e_corner = p.FastError(corner);
    EXPECT_GT(e_corner, SteeringProblem::kFastErrorTolerance) << name;
    const TerminalReport ref = p.Verify(corner);
    if (std::isfinite(e_corner) && ref.ok) {
      EXPECT_GT(MaxDiff(TerminalOf(p, corner), StateOf(ref)), 1e-3) << name;  // a wrong state, not rounding
    }
  }
}

}  // namespace
}  // namespace pendubench

namespace pendubench {
namespace {

// The one success rule: both figures at or below the threshold; straddling it is marginal; a
// failed report or a NaN first figure is a failure; a NaN check figure means there is none.
// A case that asks for it is verified in the closed loop at tf under its disturbance and observer:
// Verify (what the run contract and the confirmed target stop call) is SimulateClosedLoop's report
// at tf by the verification pair's reported method (Adams-Moulton), with the Runge-Kutta-Fehlberg
// 7(8) figure beside it at the same gain; without the request the same case is verified on the
// nominal reference.
TEST(SteeringProblem, ACaseAskingForItIsVerifiedInTheClosedLoop) {
  Case c = LoadNamedCase("case_c");
  const SteeringProblem nominal(c);
  c.verify_closed_loop = true;
  const SteeringProblem closed(c);
  const std::vector<double> theta = PaperThetaCaseA();
  SteeringProblem::ClosedLoopOptions options;
  options.horizon_s = nominal.Evaluate(theta).tf_s;
  options.sample_dt = 0;
  options.method = VerificationPair(nominal.reference_options()).reported.method;
  const SteeringProblem::ClosedLoopRun loop = closed.SimulateClosedLoop(theta, options);
  ASSERT_TRUE(loop.observer && loop.disturbance);
  const TerminalReport v = closed.Verify(theta);
  ASSERT_TRUE(v.ok) << v.message;
  EXPECT_EQ(v.ft, loop.at_tf.ft);
  EXPECT_EQ(v.q, loop.at_tf.q);
  EXPECT_NEAR(v.ft_check, v.ft, 1e-8 * v.ft);  // Adams and RK78 at rtol 1e-12 agree far below the figure
  EXPECT_NE(v.ft_check, v.ft);                 // ... and are two integrations
  const TerminalReport n = nominal.Verify(theta);
  ASSERT_TRUE(n.ok) << n.message;
  EXPECT_GT(std::abs(v.ft - n.ft), 1e-3 * n.ft);  // the disturbance moves the terminal state
  // The observer off (no [observer]): the open loop under d1.
  Case off = c;
  off.observer.enabled = false;
  SteeringProblem::ClosedLoopOptions open = options;
  open.observer = false;
  EXPECT_EQ(SteeringProblem(off).Verify(theta).ft, closed.SimulateClosedLoop(theta, open).at_tf.ft);
}

TEST(Verdict, BothFiguresDecideAndStraddlingIsMarginal) {
  EXPECT_EQ(Judge(0.5e-10, 0.9e-10, 1e-10), Verdict::kSuccess);
  EXPECT_EQ(Judge(1e-10, 1e-10, 1e-10), Verdict::kSuccess);  // at the threshold counts
  EXPECT_EQ(Judge(0.5e-10, 2e-10, 1e-10), Verdict::kMarginal);
  EXPECT_EQ(Judge(2e-10, 0.5e-10, 1e-10), Verdict::kMarginal);
  EXPECT_EQ(Judge(2e-10, 3e-10, 1e-10), Verdict::kFailure);
  EXPECT_EQ(Judge(0.5e-10, std::nan(""), 1e-10), Verdict::kSuccess);
  EXPECT_EQ(Judge(std::nan(""), std::nan(""), 1e-10), Verdict::kFailure);
  TerminalReport r;
  r.ft = 1e-12;
  r.ft_check = 1e-12;
  EXPECT_EQ(Judge(r, 1e-10), Verdict::kFailure);  // not ok
  r.ok = true;
  EXPECT_EQ(Judge(r, 1e-10), Verdict::kSuccess);
  EXPECT_STREQ(ToString(Judge(r, 1e-13)), "failure");
  // The verified report of a solution carries both figures.
  const SteeringProblem p(LoadNamedCase("case_a"));
  const TerminalReport v = p.Verify(PaperThetaCaseA());
  EXPECT_FALSE(std::isnan(v.ft_check));
  EXPECT_EQ(Judge(v, 1e-10), Verdict::kFailure);  // the printed solution misses eps0
  EXPECT_EQ(Judge(v, 1e-3), Verdict::kSuccess);
}

}  // namespace
}  // namespace pendubench
