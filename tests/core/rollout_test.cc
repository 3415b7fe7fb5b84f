#include "core/rollout.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/problem.h"
#include "tests/core/test_cases.h"

namespace pendubench {
namespace {

// The n-link rollout for n = 2 (joint 2 passive) against the two-link rollout over Case A at the
// printed solution and at a point of Case B: every step's state agrees to 4e-14 relative, and along
// the way the chain's accelerations are within 1e-15 of the paper's eqs. 2-3 in long double.
TEST(ChainRollout, TwoLinksReproduceThePendubotAtEveryStep) {
  for (const char* name : {"case_a", "case_b"}) {
    const SteeringProblem p(testing::LoadNamedCase(name));
    const Case& c = p.problem_case();
    const std::vector<double> theta = name == std::string("case_a")
                                          ? testing::PaperThetaCaseA()
                                          : std::vector<double>{3.0, 1.0, -2.0, 0.5, 0.3, 1.0, 2.0, 3.0};
    const TimeGrid grid(DefaultScheme{}, c.integrator.resolved_steps(), c.layout.harmonics());
    std::vector<State<double>> two;
    std::vector<double> torque;
    Rollout<DefaultScheme>(p.model(), grid, c.layout.Expand(theta.data()), c.start,
                           [&](int, double, const State<double>& x, double u) {
                             two.push_back(x);
                             torque.push_back(u);
                           });
    const ChainModel<2> chain(ChainFromLumped(c.model));
    const ChainState<double, 2> x0{{c.start.q1, c.start.q2}, {c.start.dq1, c.start.dq2}};
    std::vector<ChainState<double, 2>> many;
    ChainRolloutSteps<DefaultScheme>(
        chain, grid, c.layout.ExpandJoints(theta.data()), x0, 0, grid.steps(),
        [&](int, double, const ChainState<double, 2>& x, const std::array<double, 2>& tau) {
          EXPECT_EQ(tau[1], 0.0);  // joint 2 is passive
          many.push_back(x);
        });
    ASSERT_EQ(two.size(), many.size());
    auto diff = [](double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(a)); };
    // The trigonometry is the same (one SinCosNear of q2 per stage from the same anchor), the
    // solves differ: a closed-form 2x2 inverse in relative angles against LDL^T in absolute angles.
    // Both round, and 80 steps amplify a stage's rounding about 100-fold: the two-link rollout is
    // itself 1.0e-14 away from the same rollout with its accelerations rounded once from long
    // double (the chain's, 1.7e-14), so they cannot agree to 1e-14. Measured 2.75e-14 on Case A.
    double worst = 0;
    for (size_t k = 0; k < two.size(); ++k)
      worst = std::max({worst, diff(two[k].q1, many[k].q[0]), diff(two[k].q2, many[k].q[1]),
                        diff(two[k].dq1, many[k].dq[0]), diff(two[k].dq2, many[k].dq[1])});
    EXPECT_LE(worst, 4e-14) << name;
    // Per evaluation the chain is the more accurate: eqs. 2-3 and the 2x2 inverse in long double
    // against the chain's q'' at every step's state (measured 5e-16; the two-link's own 1.4e-15).
    const long double a1 = c.model.a1, a2 = c.model.a2, a3 = c.model.a3;
    double worst_acc = 0;
    for (size_t k = 0; k < two.size(); ++k) {
      const State<double>& x = two[k];
      double s2, c2;
      ::sincos(x.q2, &s2, &c2);
      const long double m11 = a1 + a2 + 2 * a3 * c2, m12 = a2 + a3 * c2, m22 = a2;
      const long double b1 = torque[k] + a3 * s2 * (2.0L * x.dq1 * x.dq2 + (long double)x.dq2 * x.dq2);
      const long double b2 = -a3 * s2 * x.dq1 * x.dq1, det = m11 * m22 - m12 * m12;
      const double exact[2] = {double((m22 * b1 - m12 * b2) / det), double((m11 * b2 - m12 * b1) / det)};
      const auto ddq =
          chain.AccelerationsFromPairs(ChainState<double, 2>{{x.q1, x.q2}, {x.dq1, x.dq2}}, {torque[k], 0.0},
                                       ChainModel<2>::PairsFromRelative<double>({0.0, s2}, {1.0, c2}));
      worst_acc = std::max({worst_acc, diff(exact[0], ddq[0]), diff(exact[1], ddq[1])});
    }
    EXPECT_LE(worst_acc, 1e-15) << name;
  }
}

TEST(ChainRollout, RejectsALayoutWithoutOneSeriesPerActiveJoint) {
  const ChainModel<3> chain(
      ChainFromLinks(std::vector<LinkParams>(3, {1, 1, 0.5, 1.0 / 3, InertiaAbout::kJoint}), {2}));
  const TimeGrid grid(DefaultScheme{}, 10, 2);
  JointHarmonics<double> h;
  h.joints = 1;  // joints 1 and 3 are active: two series needed
  h.joint[0].d = 2;
  h.joint[0].w = 3;
  EXPECT_THROW(ChainRolloutSteps<DefaultScheme>(chain, grid, h, ChainState<double, 3>{}, 0, 10,
                                                [](int, double, const auto&, const auto&) {}),
               std::invalid_argument);
}

}  // namespace
}  // namespace pendubench
