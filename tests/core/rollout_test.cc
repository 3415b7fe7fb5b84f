#include "core/rollout.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/problem.h"
#include "tests/core/test_cases.h"

namespace pendubench {
namespace {

// The n-link rollout for n = 2 (joint 2 passive) against the two-link rollout over Case A at the
// printed solution and at a point of Case B: every step's state agrees to 1e-14.
TEST(ChainRollout, TwoLinksReproduceThePendubotAtEveryStep) {
  for (const char* name : {"case_a", "case_b"}) {
    const SteeringProblem p(testing::LoadNamedCase(name));
    const Case& c = p.problem_case();
    const std::vector<double> theta = name == std::string("case_a")
                                          ? testing::PaperThetaCaseA()
                                          : std::vector<double>{3.0, 1.0, -2.0, 0.5, 0.3, 1.0, 2.0, 3.0};
    const TimeGrid grid(DefaultScheme{}, c.integrator.resolved_steps(), c.layout.harmonics());
    std::vector<State<double>> two;
    Rollout<DefaultScheme>(p.model(), grid, c.layout.Expand(theta.data()), c.start,
                           [&](int, double, const State<double>& x, double) { two.push_back(x); });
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
    // Relative to each component's size: the rounding of two formulations (relative angles and a
    // closed-form 2x2 inverse against absolute angles and LDL^T) accumulated over 80 steps; measured
    // 1.1e-14 on Case A, 2e-14 allowed.
    double worst = 0;
    auto diff = [](double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(a)); };
    for (size_t k = 0; k < two.size(); ++k)
      worst = std::max({worst, diff(two[k].q1, many[k].q[0]), diff(two[k].q2, many[k].q[1]),
                        diff(two[k].dq1, many[k].dq[0]), diff(two[k].dq2, many[k].dq[1])});
    EXPECT_LE(worst, 2e-14) << name;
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
