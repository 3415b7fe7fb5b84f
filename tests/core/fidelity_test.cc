// The fast integrator's fidelity (core/fidelity.h): the automatic choice, the explicit override,
// how a rollout at k times the base steps is charged, and the Objective's refinement at a false
// target.
#include "core/fidelity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/objective.h"
#include "core/problem.h"
#include "core/random.h"
#include "core/reference.h"
#include "tests/core/test_cases.h"

namespace pendubench {
namespace {

using testing::LoadNamedCase;
using testing::PaperThetaCaseA;

TEST(Fidelity, RolloutWeightIsTheStepsOverTheBaseRoundedUp) {
  EXPECT_EQ(RolloutWeight(40), 1);
  EXPECT_EQ(RolloutWeight(80), 1);
  EXPECT_EQ(RolloutWeight(81), 2);
  EXPECT_EQ(RolloutWeight(240), 3);
  EXPECT_EQ(RolloutWeight(1920), 24);
}

TEST(Fidelity, AnExplicitStepCountIsKeptAndNeverRefined) {
  Case c = LoadNamedCase("three_link_passive_middle");
  c.integrator.steps = 240;
  const FidelityChoice f = ChooseFidelity(c);
  EXPECT_FALSE(f.automatic);
  EXPECT_EQ(f.steps, 240);
  const SteeringProblem p(c);
  EXPECT_EQ(p.steps(), 240);
  EXPECT_EQ(p.rollout_weight(), 3);
  EXPECT_EQ(p.Refined(), nullptr);
}

TEST(Fidelity, TheAutomaticChoiceIsDeterministicAndMeetsItsToleranceAgainstTheReference) {
  for (const char* name : {"case_a", "three_link_passive_first", "four_link_passive_third"}) {
    Case c = LoadNamedCase(name);
    c.integrator.steps = 0;  // automatic, whatever the file says
    const FidelityChoice a = ChooseFidelity(c), b = ChooseFidelity(c);
    EXPECT_TRUE(a.automatic) << name;
    EXPECT_EQ(a.steps, b.steps) << name;
    EXPECT_EQ(a.points, fidelity::kPoints) << name;
    EXPECT_TRUE(a.met) << name;
    EXPECT_LE(a.error, fidelity::kTolerance) << name;
    EXPECT_EQ(a.steps % IntegratorSettings::kBaseSteps, 0) << name;
    // The rung below it did not meet the tolerance (or it is the base rung).
    if (a.steps > IntegratorSettings::kBaseSteps) {
      EXPECT_GT(a.base_error, fidelity::kTolerance) << name;
    }
  }
  // The paper's arm is accurate at the base steps: its rows keep their cost.
  EXPECT_EQ(SteeringProblem(LoadNamedCase("case_a")).steps(), IntegratorSettings::kBaseSteps);
}

TEST(Fidelity, ARolloutAtKTimesTheBaseStepsCountsK) {
  Case c = LoadNamedCase("case_a");
  c.integrator.steps = 240;
  const SteeringProblem p(c);
  Objective obj(p, Budget{0, 0, 0});
  const std::vector<double> theta = PaperThetaCaseA();
  obj.Evaluate(theta);
  EXPECT_EQ(obj.rollouts(), 1);
  EXPECT_EQ(obj.cost(), 3);
  double r[4], jac[4 * 8];
  obj.Jacobian(theta, r, jac);
  EXPECT_EQ(obj.derivative_rollouts(), 1);
  EXPECT_EQ(obj.cost(), 3 + 3 * 9);  // a Jacobian: n + 1 rollouts at this fidelity
  Objective budgeted(p, Budget{30, 0, 0});
  EXPECT_EQ(budgeted.remaining_rollouts(), 10);  // 30 base rollouts buy 10 at three times the steps
}

TEST(Fidelity, ARefinedProblemHasTwiceTheStepsAndTheSameReference) {
  Case c = LoadNamedCase("case_a");
  c.integrator.steps = 0;
  const SteeringProblem p(c);
  const std::unique_ptr<const Problem> finer = p.Refined();
  ASSERT_NE(finer, nullptr);
  const auto& fine = static_cast<const SteeringProblem&>(*finer);
  EXPECT_EQ(fine.steps(), 2 * p.steps());
  EXPECT_EQ(fine.fidelity().refinements, 1);
  EXPECT_EQ(fine.rollout_weight(), 2);
  const std::vector<double> theta = PaperThetaCaseA();
  EXPECT_EQ(fine.Verify(theta).ft, p.Verify(theta).ft);
  // Closer to the reference than the coarse rollout.
  const double reference = p.Verify(theta).ft;
  EXPECT_LE(std::abs(fine.Fitness(theta) - reference), std::abs(p.Fitness(theta) - reference) + 1e-15);
}

// A coarse fast model's false target: at 10 steps the paper's Case A solution region is badly
// integrated, so a point the coarse model calls a target is one the reference rejects with states far
// apart; the Objective's target check then moves the run to twice the steps and charges the rest at
// that weight.
TEST(Fidelity, ARejectedTargetWithTheStatesApartRefinesTheRun) {
  const SteeringProblem p = testing::CoarseCaseA();  // a false target at 10 steps
  const std::vector<double> theta = PaperThetaCaseA();
  const double ft = p.Fitness(theta);
  const TerminalReport reference = p.Verify(theta);
  ASSERT_GT(reference.ft, ft * (1 + 1e-9)) << "the coarse figure must be a false target";
  ASSERT_GT(Objective::Disagreement(p.Evaluate(theta), reference), Objective::kRefineTolerance);
  Objective obj(p, Budget{0, 0, ft * (1 + 1e-9)});  // the point is a "target" of the coarse model
  obj.Evaluate(theta);
  EXPECT_EQ(obj.rejected_targets(), 1);
  EXPECT_EQ(obj.refinements(), 1);
  EXPECT_EQ(static_cast<const SteeringProblem&>(obj.problem()).steps(), 20);
  EXPECT_EQ(obj.cost(), 1 + 1);  // the point's rollout, then its figure again at 20 steps (weight 1)
  EXPECT_EQ(obj.best_ft(), obj.problem().Fitness(theta));
}

}  // namespace
}  // namespace pendubench
