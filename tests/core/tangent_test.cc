#include "core/tangent.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/problem.h"
#include "tests/core/jacobian_check.h"
#include "tests/core/test_cases.h"

namespace pendubench {
namespace {

// Case A with D harmonics (phi1 fixed: 2 D free parameters), and a theta inside the box.
SteeringProblem WithHarmonics(int d) {
  Case c = testing::LoadNamedCase("case_a");
  c.layout = ControllerLayout::Paper(d, 2.0, 10.0, 2.0);
  return SteeringProblem(c);
}

std::vector<double> SomeTheta(const SteeringProblem& p) {
  std::vector<double> theta(p.num_parameters());
  theta[0] = 4.5;
  for (size_t j = 1; j < theta.size(); ++j) theta[j] = 0.9 * std::sin(1.7 * j) + (j > theta.size() / 2 ? 3.0 : 0.0);
  return theta;
}

// d end / d(theta, start) of a segment against central differences of SegmentEnd, for direction
// counts that take one narrow pass (D = 2: 4 + 4), one wide pass (D = 4: 8 + 4) and several wide
// passes (D = 16: 32 + 4, three passes of 12).
TEST(TangentRollout, SegmentJacobianMatchesCentralDifferencesForEveryPassLayout) {
  for (int d : {2, 4, 16}) {
    const SteeringProblem p = WithHarmonics(d);
    const std::vector<double> theta = SomeTheta(p);
    const int n = p.num_parameters(), w = n + 4, b = 10, e = 50;
    const State<double> start{0.3, -0.2, 0.5, -0.4};
    std::vector<double> jac(4 * w);
    State<double> end;
    ASSERT_TRUE(p.SegmentJacobian(theta, start, b, e, &end, jac)) << d;
    State<double> value_end;
    ASSERT_TRUE(p.SegmentEnd(theta, start, b, e, &value_end));
    EXPECT_EQ(end.q1, value_end.q1);
    EXPECT_EQ(end.dq2, value_end.dq2);
    for (int j = 0; j < w; ++j) {
      std::vector<double> tp = theta, tm = theta;
      double sp[4] = {start.q1, start.q2, start.dq1, start.dq2}, sm[4] = {start.q1, start.q2, start.dq1, start.dq2};
      const double h = 1e-6;
      if (j < n) {
        tp[j] += h;
        tm[j] -= h;
      } else {
        sp[j - n] += h;
        sm[j - n] -= h;
      }
      State<double> ep, em;
      ASSERT_TRUE(p.SegmentEnd(tp, {sp[0], sp[1], sp[2], sp[3]}, b, e, &ep));
      ASSERT_TRUE(p.SegmentEnd(tm, {sm[0], sm[1], sm[2], sm[3]}, b, e, &em));
      const double fd[4] = {(ep.q1 - em.q1) / (2 * h), (ep.q2 - em.q2) / (2 * h), (ep.dq1 - em.dq1) / (2 * h),
                            (ep.dq2 - em.dq2) / (2 * h)};
      for (int i = 0; i < 4; ++i)
        EXPECT_NEAR(jac[i * w + j], fd[i], 1e-6 * std::max(1.0, std::abs(fd[i])))
            << "D " << d << " row " << i << " column " << j;
    }
  }
}

// The full-period Jacobians on the wide path: D = 16 has 32 free parameters (three passes).
TEST(TangentRollout, ManyParameterJacobiansMatchCentralDifferences) {
  const SteeringProblem p = WithHarmonics(16);
  testing::ExpectJacobiansMatchCentralDifferences(p, SomeTheta(p), "D 16");
}

}  // namespace
}  // namespace pendubench
