#include "core/chain_problem.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <vector>

#include "core/problem.h"
#include "tests/core/jacobian_check.h"
#include "tests/core/test_cases.h"

namespace pendubench {
namespace {

// Every committed arm: the paper's two links and the chains, through the same problem.
const char* const kChainCases[] = {"case_a",
                                   "case_b",
                                   "three_link_passive_last",
                                   "three_link_passive_middle",
                                   "three_link_passive_first",
                                   "four_link_passive_third"};

std::vector<double> SomeTheta(const SteeringProblem& p) {
  std::vector<double> theta(p.num_parameters());
  theta[0] = 4.5;
  for (size_t j = 1; j < theta.size(); ++j) theta[j] = 1.2 * std::sin(1.3 * double(j)) + 0.4;
  return theta;
}

TEST(ChainProblem, ResidualsJacobiansAndReportsForEveryPattern) {
  for (const char* name : kChainCases) {
    SCOPED_TRACE(name);
    const SteeringProblem p(testing::LoadNamedCase(name));
    const int links = p.links(), m = 2 * links, n = p.num_parameters();
    EXPECT_EQ(p.num_residuals(), m);
    EXPECT_EQ(p.num_constraints(), m);
    ASSERT_NE(p.segments(), nullptr);
    EXPECT_EQ(p.segments()->state_size(), m);
    const std::vector<double> theta = SomeTheta(p);
    // |r|^2 = ft, and the constraints carry the same terminal state.
    std::vector<double> r(m), c(m), jac(m * n), cjac(m * n), rj(m), cj(m);
    ASSERT_TRUE(p.Residuals(theta, r));
    double sum = 0;
    for (double v : r) sum += v * v;
    const double ft = p.Fitness(theta);
    EXPECT_NEAR(sum, ft, 1e-13 * ft);
    double fc = 0;
    ASSERT_TRUE(p.Constraints(theta, c, &fc));
    EXPECT_NEAR(fc, ft, 1e-13 * ft);
    // Jacobians against central differences.
    ASSERT_TRUE(p.Jacobian(theta, rj, jac));
    ASSERT_TRUE(p.ConstraintJacobian(theta, cj, cjac, nullptr));
    for (int i = 0; i < m; ++i) {
      EXPECT_NEAR(rj[i], r[i], 1e-13);
      EXPECT_NEAR(cj[i], c[i], 1e-13);
    }
    for (int j = 0; j < n; ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(theta[j]));
      std::vector<double> tp = theta, tm = theta, rp(m), rm(m), cp(m), cm(m);
      tp[j] += h;
      tm[j] -= h;
      ASSERT_TRUE(p.Residuals(tp, rp) && p.Residuals(tm, rm));
      ASSERT_TRUE(p.Constraints(tp, cp, nullptr) && p.Constraints(tm, cm, nullptr));
      for (int i = 0; i < m; ++i) {
        const double fd = (rp[i] - rm[i]) / (2 * h), fdc = (cp[i] - cm[i]) / (2 * h);
        EXPECT_NEAR(jac[i * n + j], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "r" << i << " d" << j;
        EXPECT_NEAR(cjac[i * n + j], fdc, 1e-6 * std::max(1.0, std::abs(fdc))) << "c" << i << " d" << j;
      }
    }
    // The fast integrator and CVODES agree at the default steps; the report has every joint.
    const TerminalReport fast = p.Evaluate(theta), ref = p.Verify(theta);
    ASSERT_TRUE(fast.ok && ref.ok) << ref.message;
    ASSERT_EQ(ref.q.size(), size_t(links));
    ASSERT_EQ(ref.err_q.size(), size_t(links));
    for (int j = 0; j < links; ++j) {
      EXPECT_NEAR(fast.q[j], ref.q[j], 1e-8);
      EXPECT_NEAR(fast.dq[j], ref.dq[j], 1e-8);
      EXPECT_NEAR(ref.err_q[j], ref.q[j] - p.problem_case().target_q[j], 1e-15);
    }
    EXPECT_NEAR(fast.ft, ft, 1e-15 * ft);
  }
}

// The terminal equalities have rank 2n - 1: L(tf) = L(0) for every theta (joint 1 active: a full
// period of zero-mean torque; joint 1 passive: L conserved), so dL(x(tf))/dtheta = 0 is a left
// null vector of dc/dtheta (c = (q - qd, q')), and no other dependency remains.
TEST(ChainProblem, TerminalEqualitiesHaveOneDependentRow) {
  for (const char* name : kChainCases) {
    SCOPED_TRACE(name);
    const SteeringProblem p(testing::LoadNamedCase(name));
    const SteeringProblem& chain = p;
    const int links = p.links(), m = 2 * links, n = p.num_parameters();
    const std::vector<double> theta = SomeTheta(p);
    std::vector<double> c(m), cjac(m * n), x(m);
    ASSERT_TRUE(p.ConstraintJacobian(theta, c, cjac, nullptr));
    ASSERT_TRUE(chain.Terminal(theta, x));
    // L(tf) = L(0) = 0 from rest, to the integrator's error.
    EXPECT_LT(std::abs(chain.AngularMomentum(x)), 1e-8);
    // dL/dx by central differences, then dL/dtheta = dL/dx dx/dtheta (dx/dtheta = dc/dtheta).
    Eigen::MatrixXd jc =
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(cjac.data(), m, n);
    Eigen::RowVectorXd dl(m);
    for (int i = 0; i < m; ++i) {
      std::vector<double> xp = x, xm = x;
      xp[i] += 1e-6;
      xm[i] -= 1e-6;
      dl[i] = (chain.AngularMomentum(xp) - chain.AngularMomentum(xm)) / 2e-6;
    }
    const Eigen::RowVectorXd dl_dtheta = dl * jc;
    EXPECT_LT(dl_dtheta.norm(), 1e-6 * dl.norm() * jc.norm());
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(jc);
    const Eigen::VectorXd sv = svd.singularValues();
    EXPECT_LT(sv[m - 1], 1e-6 * sv[0]);  // the dependent row
    EXPECT_GT(sv[m - 2], 1e-4 * sv[0]);  // and only one
    // The structural statement: every row but q1'(tf), and those rows have full rank.
    std::vector<int> expected;
    for (int i = 0; i < m; ++i)
      if (i != links) expected.push_back(i);
    EXPECT_EQ(p.independent_constraints(), expected);
    Eigen::MatrixXd kept(m - 1, n);
    for (int k = 0; k < m - 1; ++k) kept.row(k) = jc.row(expected[k]);
    const Eigen::VectorXd sk = Eigen::JacobiSVD<Eigen::MatrixXd>(kept).singularValues();
    EXPECT_GT(sk[m - 2], 1e-4 * sk[0]);
  }
}

// Multiple shooting: segments chained over [0, steps) reproduce the single-shooting terminal state,
// and the segment Jacobian d end / d(theta, start) matches central differences.
// d end / d(theta, start) of the segment [b, e) from start, row-major state x (parameters + state),
// against central differences of the segment's values (step 1e-6, tolerance 1e-6 relative).
void ExpectSegmentJacobianMatchesDifferences(const ShootingSegments& seg, const std::vector<double>& theta,
                                             const std::vector<double>& start, int b, int e,
                                             const std::vector<double>& jac, const std::string& label) {
  const int n = static_cast<int>(theta.size()), m = seg.state_size(), w = n + m;
  for (int j = 0; j < w; ++j) {
    std::vector<double> tp = theta, tm = theta, sp = start, sm = start, ep(m), em(m);
    const double h = 1e-6;
    if (j < n) {
      tp[j] += h;
      tm[j] -= h;
    } else {
      sp[j - n] += h;
      sm[j - n] -= h;
    }
    ASSERT_TRUE(seg.Segment(tp, sp, b, e, ep, {}) && seg.Segment(tm, sm, b, e, em, {})) << label;
    for (int i = 0; i < m; ++i) {
      const double fd = (ep[i] - em[i]) / (2 * h);
      EXPECT_NEAR(jac[i * w + j], fd, 1e-6 * std::max(1.0, std::abs(fd))) << label << " row " << i << " column " << j;
    }
  }
}

TEST(ChainProblem, SegmentsChainToTheTerminalStateAndHaveTheirJacobian) {
  for (const char* name : kChainCases) {
    SCOPED_TRACE(name);
    const SteeringProblem p(testing::LoadNamedCase(name));
    const ShootingSegments& seg = *p.segments();
    const std::vector<double> theta = SomeTheta(p);
    const int m = seg.state_size(), n = p.num_parameters(), w = n + m, steps = p.steps();
    ASSERT_EQ(m, p.state_size());
    std::vector<double> x = seg.initial_state(), end(m), terminal(m);
    const int cuts[] = {0, steps / 6, steps / 2, steps / 2 + 1, steps};
    for (int k = 0; k + 1 < 5; ++k) {
      ASSERT_TRUE(seg.Segment(theta, x, cuts[k], cuts[k + 1], end, {}));
      x = end;
    }
    ASSERT_TRUE(p.Terminal(theta, terminal));
    for (int i = 0; i < m; ++i) EXPECT_NEAR(x[i], terminal[i], 1e-13) << i;
    std::vector<double> start(m);
    for (int i = 0; i < m; ++i) start[i] = 0.1 * (i + 1) * (i % 2 ? -1 : 1);
    std::vector<double> jac(m * w), value_end(m);
    const int b = steps / 4, e = (9 * steps) / 16;
    ASSERT_TRUE(seg.Segment(theta, start, b, e, end, jac));
    ASSERT_TRUE(seg.Segment(theta, start, b, e, value_end, {}));
    for (int i = 0; i < m; ++i) EXPECT_NEAR(end[i], value_end[i], 1e-13);  // Jet arithmetic rounds differently
    ExpectSegmentJacobianMatchesDifferences(seg, theta, start, b, e, jac, name);
    EXPECT_THROW(seg.Segment(theta, start, 5, 4, end, {}), std::invalid_argument);
    EXPECT_THROW(seg.Segment(theta, std::vector<double>(m + 1), 0, 1, end, {}), std::invalid_argument);
  }
}

TEST(ChainProblem, BadThetaGivesDefinedFailure) {
  const SteeringProblem p(testing::LoadNamedCase("three_link_passive_middle"));
  std::vector<double> theta = SomeTheta(p);
  theta[2] = std::nan("");
  EXPECT_EQ(p.Fitness(theta), Problem::kFailureFitness);
  std::vector<double> r(6), jac(6 * theta.size());
  EXPECT_FALSE(p.Residuals(theta, r));
  EXPECT_FALSE(p.Jacobian(theta, r, jac));
  EXPECT_FALSE(p.Verify(theta).ok);
  theta = SomeTheta(p);
  theta[0] = -1;
  EXPECT_EQ(p.Fitness(theta), Problem::kFailureFitness);
  EXPECT_FALSE(p.Evaluate(theta).ok);
  theta.pop_back();
  EXPECT_EQ(p.Fitness(theta), Problem::kFailureFitness);
}

// The tangent's passes: Case A with D harmonics (phi1 fixed: 2 D free parameters) takes its segment
// Jacobian in one narrow pass (D = 2: 4 + 4 directions), one wide pass (D = 4: 8 + 4) and several
// passes (D = 16: 32 + 4); each against central differences of the segment's values.
SteeringProblem CaseAWithHarmonics(int d) {
  Case c = testing::LoadNamedCase("case_a");
  c.layout = ControllerLayout::Paper(d, 2.0, 10.0, 2.0);
  return SteeringProblem(c);
}

std::vector<double> HarmonicTheta(const SteeringProblem& p) {
  std::vector<double> theta(p.num_parameters());
  theta[0] = 4.5;
  for (size_t j = 1; j < theta.size(); ++j) theta[j] = 0.9 * std::sin(1.7 * j) + (j > theta.size() / 2 ? 3.0 : 0.0);
  return theta;
}

TEST(ChainProblem, SegmentJacobianMatchesCentralDifferencesForEveryPassLayout) {
  for (int d : {2, 4, 16}) {
    const SteeringProblem p = CaseAWithHarmonics(d);
    const ShootingSegments& seg = *p.segments();
    const std::vector<double> theta = HarmonicTheta(p);
    const int n = p.num_parameters(), w = n + 4, b = 10, e = 50;
    const std::vector<double> start{0.3, -0.2, 0.5, -0.4};
    std::vector<double> jac(4 * w), end(4), value_end(4);
    ASSERT_TRUE(seg.Segment(theta, start, b, e, end, jac)) << d;
    ASSERT_TRUE(seg.Segment(theta, start, b, e, value_end, {}));
    EXPECT_EQ(end, value_end);  // a Jet's value part is the double arithmetic
    ExpectSegmentJacobianMatchesDifferences(seg, theta, start, b, e, jac, "D " + std::to_string(d));
  }
}

// The full-period Jacobians with many directions: D = 16 has 32 free parameters (four passes).
TEST(ChainProblem, ManyParameterJacobiansMatchCentralDifferences) {
  const SteeringProblem p = CaseAWithHarmonics(16);
  testing::ExpectJacobiansMatchCentralDifferences(p, HarmonicTheta(p), "D 16");
}

}  // namespace
}  // namespace pendubench
