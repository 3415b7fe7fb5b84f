#include "core/rollout.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/problem.h"
#include "tests/core/test_cases.h"

namespace pendubench {
namespace {

// The Pendubot through the chain rollout (n = 2, joint 2 passive) over Case A at the printed
// solution and at a point of Case B: at every step's state the accelerations the rollout uses (the
// paper's closed form) are within 1.5e-15 of eqs. 2-3 evaluated in long double, and within 1e-14 of
// the chain's general solve (LDL^T in absolute angles) that every longer chain takes.
TEST(ChainRollout, TwoLinksFollowThePapersEquationsAtEveryStep) {
  for (const char* name : {"case_a", "case_b"}) {
    const Case c = testing::LoadNamedCase(name);
    const std::vector<double> theta = name == std::string("case_a")
                                          ? testing::PaperThetaCaseA()
                                          : std::vector<double>{3.0, 1.0, -2.0, 0.5, 0.3, 1.0, 2.0, 3.0};
    const TimeGrid grid(DefaultScheme{}, c.integrator.resolved_steps(), c.layout.harmonics());
    const ChainModel<2> chain(c.model);
    std::vector<ChainState<double, 2>> states;
    std::vector<double> torque;
    ChainRolloutSteps<DefaultScheme>(
        chain, grid, c.layout.ExpandJoints(theta.data()), testing::StartState<2>(c), 0, grid.steps(),
        [&](int, double, const ChainState<double, 2>& x, const std::array<double, 2>& tau) {
          EXPECT_EQ(tau[1], 0.0);  // joint 2 is passive
          states.push_back(x);
          torque.push_back(tau[0]);
        });
    ASSERT_EQ(states.size(), size_t(grid.steps()));
    auto diff = [](double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(a)); };
    const ModelParams lumped = LumpedFromChain(c.model);
    const long double a1 = lumped.a1, a2 = lumped.a2, a3 = lumped.a3;
    double worst_exact = 0, worst_general = 0;
    for (size_t k = 0; k < states.size(); ++k) {
      const ChainState<double, 2>& x = states[k];
      double s2, c2;
      ::sincos(x.q[1], &s2, &c2);
      const long double m11 = a1 + a2 + 2 * a3 * c2, m12 = a2 + a3 * c2, m22 = a2;
      const long double b1 = torque[k] + a3 * s2 * (2.0L * x.dq[0] * x.dq[1] + (long double)x.dq[1] * x.dq[1]);
      const long double b2 = -a3 * s2 * x.dq[0] * x.dq[0], det = m11 * m22 - m12 * m12;
      const double exact[2] = {double((m22 * b1 - m12 * b2) / det), double((m11 * b2 - m12 * b1) / det)};
      const auto pairs = ChainModel<2>::PairsFromRelative<double>({0.0, s2}, {1.0, c2});
      const auto ddq = chain.AccelerationsFromPairs(x, {torque[k], 0.0}, pairs);
      const auto general = chain.AccelerationsByFactorisation(x, {torque[k], 0.0}, pairs);
      worst_exact = std::max({worst_exact, diff(exact[0], ddq[0]), diff(exact[1], ddq[1])});
      worst_general = std::max({worst_general, diff(general[0], ddq[0]), diff(general[1], ddq[1])});
    }
    EXPECT_LE(worst_exact, 1.5e-15) << name;
    EXPECT_LE(worst_general, 1e-14) << name;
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
