// The run contract's verification margin (CompleteRun): a run succeeds only when both reference
// figures are at or below eps0, and is marginal when they straddle it.
#include "optimizers/optimizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tests/core/test_cases.h"
#include "tests/optimizers/test_problems.h"

namespace pendubench {
namespace {

constexpr double kEps0 = 1e-6;

// |x|^2 on [-1, 1]^2 (a sphere, or with check_factor > 0 one whose verification also reports a check
// figure check_factor times the exact ft).
class TwoFigureSphere final : public testing::LeastSquaresTestProblem {
 public:
  explicit TwoFigureSphere(double check_factor)
      : LeastSquaresTestProblem("sphere", {-1, -1}, {1, 1}, {0, 0}, kEps0), check_factor_(check_factor) {}
  int num_residuals() const override { return 2; }
  bool Residuals(std::span<const double> x, std::span<double> r) const override {
    r[0] = x[0], r[1] = x[1];
    return Finite(x);
  }
  TerminalReport Verify(std::span<const double> x) const override {
    TerminalReport rep = Evaluate(x);
    if (check_factor_ > 0) rep.ft_check = check_factor_ * rep.ft;
    return rep;
  }

 private:
  void ResidualJacobian(std::span<const double>, std::span<double> j) const override {
    j[0] = 1, j[1] = 0, j[2] = 0, j[3] = 1;
  }
  double check_factor_;
};

Result CompleteAt(const Problem& p, double ft) {
  const std::vector<double> x = {std::sqrt(ft), 0};
  Objective objective(p, Budget{10, 0, 0}, nullptr);
  objective.Evaluate(x);
  return CompleteRun(objective, RunContext{}, SearchOutcome(Status::kConverged, "test"));
}

TEST(CompleteRun, TwoFiguresStraddlingEps0MakeAMarginalRun) {
  const TwoFigureSphere straddles(1.5), agrees(1.01);
  const Result marginal = CompleteAt(straddles, 0.8e-6);  // 0.8 and 1.2 eps0
  EXPECT_FALSE(marginal.success);
  EXPECT_TRUE(marginal.marginal);
  EXPECT_NEAR(marginal.verified.ft_check, 1.2e-6, 1e-12);
  const Result success = CompleteAt(agrees, 0.8e-6);
  EXPECT_TRUE(success.success);
  EXPECT_FALSE(success.marginal);
  const Result failure = CompleteAt(agrees, 2e-6);
  EXPECT_FALSE(failure.success);
  EXPECT_FALSE(failure.marginal);
  // A problem without a check figure (NaN) decides on its one figure.
  const Result single = CompleteAt(TwoFigureSphere(0), 0.8e-6);
  EXPECT_TRUE(std::isnan(single.verified.ft_check));
  EXPECT_TRUE(single.success);
  EXPECT_FALSE(single.marginal);
}

// A backend whose best point lies one ulp outside the box (the phase 6.283185307179587 over an upper
// bound of 6.283185307179586 seen in committed rows): the reported point is projected onto the box
// and verified there, its ft re-taken at the projected point.
TEST(CompleteRun, AReportedPointOutsideTheBoxIsProjectedOntoIt) {
  const TwoFigureSphere p(1.01);
  Objective objective(p, Budget{10, 0, 0}, nullptr);
  const std::vector<double> outside = {std::nextafter(1.0, 2.0), -0.5};
  objective.Evaluate(outside);
  const Result r = CompleteRun(objective, RunContext{}, SearchOutcome(Status::kConverged, "test"));
  ASSERT_EQ(r.theta.size(), 2u);
  EXPECT_EQ(r.theta[0], 1.0);
  EXPECT_EQ(r.theta[1], -0.5);
  EXPECT_EQ(r.ft, p.Fitness(r.theta));
  EXPECT_EQ(r.verified.ft, p.Verify(r.theta).ft);
  EXPECT_EQ(r.rollouts, 1);  // the projection's evaluation is the report's, not the search's
  // A reported point (SearchOutcome::reported_theta) is projected too; one inside is left alone.
  SearchOutcome reported(Status::kConverged, "test");
  reported.reported_theta = std::vector<double>{-0.25, std::nextafter(-1.0, -2.0)};
  reported.reported_ft = 0;
  const Result s = CompleteRun(objective, RunContext{}, reported);
  EXPECT_EQ(s.theta, (std::vector<double>{-0.25, -1.0}));
  EXPECT_EQ(s.ft, p.Fitness(s.theta));
  std::vector<double> inside = {0.5, -0.5};
  EXPECT_FALSE(ProjectOntoBox(p.bounds(), &inside));
  EXPECT_EQ(inside, (std::vector<double>{0.5, -0.5}));
}

// A verified Case A solution (results/portfolio/cases, a portfolio run: verified ft 5.4e-14).
std::vector<double> CaseASolutionForPolish() {
  return {5.174643288820498, 4.252862329674998,  -4.230066877727575, 6.180142010035199,
          5.486762655976863, 1.0897410498985098, 3.4209773746396577, 0.9254023040491292};
}

// The reference polish (core/polish.h) at the run's end: off, the near miss stays a failure; on,
// it is verified, its cost part of the run's.
TEST(Polish, TheRunContractPolishesTheBestPointWhenAsked) {
  const SteeringProblem& p = testing::CaseAProblem();
  std::vector<double> theta = CaseASolutionForPolish();
  theta[1] += 2e-3;
  for (const bool on : {false, true}) {
    Budget budget{0, 0, 0};  // no target stop, so no fidelity check either: only the polish spends
    budget.polish = on;
    Objective obj(p, budget);
    obj.Evaluate(theta);
    const Result r = CompleteRun(obj, RunContext{}, SearchOutcome(Status::kStalled));
    EXPECT_EQ(r.polish, on);
    EXPECT_EQ(r.success, on) << "polish " << on;
    EXPECT_EQ(r.polish_steps > 0, on);
    EXPECT_EQ(r.cost, 1 + r.polish_cost);
  }
}

}  // namespace
}  // namespace pendubench
