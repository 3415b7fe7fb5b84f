// One conformance suite over every Problem implementation, as the optimizer one is over every
// optimizer: whatever an optimizer may call must agree with itself. For each problem, at seeded
// points of its box: |r|^2 = Fitness; the residual and constraint Jacobians against central
// differences; the constraints consistent with the terminal report and with Fitness; the rows
// independent_constraints() names independent; shooting segments, where offered, chain to the
// single-shooting terminal state and have the right Jacobian; periods() are periods; and the
// failure contract for non-finite theta.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "core/problem.h"
#include "core/random.h"
#include "optimizers/constraint_rank.h"
#include "tests/core/test_cases.h"
#include "tests/optimizers/test_problems.h"

namespace pendubench {
namespace {

struct Entry {
  std::string name;
  std::function<std::unique_ptr<Problem>()> make;
};

void PrintTo(const Entry& e, std::ostream* os) { *os << e.name; }

std::vector<Entry> Entries() {
  auto steering = [](const std::string& c) {
    return Entry{c, [c] { return std::make_unique<SteeringProblem>(testing::LoadNamedCase(c)); }};
  };
  return {steering("case_a"),
          steering("case_b"),
          steering("case_c"),
          steering("three_link_passive_last"),
          steering("three_link_passive_middle"),
          steering("three_link_passive_first"),
          steering("four_link_passive_third"),
          {"sphere4", [] { return std::make_unique<testing::ShiftedSphere>(4); }},
          {"rosenbrock", [] { return std::make_unique<testing::Rosenbrock>(); }}};
}

class ProblemConformance : public ::testing::TestWithParam<Entry> {
 protected:
  void SetUp() override { problem_ = GetParam().make(); }
  // Seeded points of the box, away from its faces so central differences stay inside.
  std::vector<std::vector<double>> Points(int count) const {
    Bounds box = problem_->bounds();
    for (size_t j = 0; j < box.lower.size(); ++j) {
      const double margin = 0.05 * (box.upper[j] - box.lower[j]);
      box.lower[j] += margin;
      box.upper[j] -= margin;
    }
    std::vector<std::vector<double>> out;
    for (int k = 0; k < count; ++k) out.push_back(DrawUniformStart(100 + k, box));
    return out;
  }
  // Central differences of f: R^n -> R^m, row-major m x n.
  static std::vector<double> CentralDifferences(
      const std::function<void(std::span<const double>, std::span<double>)>& f, std::vector<double> x, int m) {
    const int n = static_cast<int>(x.size());
    std::vector<double> jac(static_cast<size_t>(m) * n), plus(m), minus(m);
    for (int j = 0; j < n; ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(x[j])), x0 = x[j];
      x[j] = x0 + h;
      f(x, plus);
      x[j] = x0 - h;
      f(x, minus);
      x[j] = x0;
      for (int i = 0; i < m; ++i) jac[static_cast<size_t>(i) * n + j] = (plus[i] - minus[i]) / (2 * h);
    }
    return jac;
  }
  static void ExpectClose(const std::vector<double>& a, const std::vector<double>& b, double rel, const char* what) {
    double scale = 1e-8;
    for (double v : b) scale = std::max(scale, std::abs(v));
    for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], rel * scale) << what << " entry " << i;
  }
  std::unique_ptr<Problem> problem_;
};

TEST_P(ProblemConformance, SumOfSquaredResidualsIsTheFitness) {
  std::vector<double> r(problem_->num_residuals());
  for (const auto& x : Points(5)) {
    ASSERT_TRUE(problem_->Residuals(x, r));
    double s = 0;
    for (double v : r) s += v * v;
    const double ft = problem_->Fitness(x);
    EXPECT_NEAR(s, ft, 1e-12 * std::max(1e-300, ft));
    EXPECT_DOUBLE_EQ(problem_->Evaluate(x).ft, ft);
  }
}

// periods(): one entry per parameter; where it names a period the residuals repeat after it (to
// roundoff: the rollout sees a shifted phase), and the Fourier series' phases are the ones with one.
TEST_P(ProblemConformance, PeriodsArePeriodsOfTheResiduals) {
  const std::vector<double> periods = problem_->periods();
  ASSERT_EQ(static_cast<int>(periods.size()), problem_->num_parameters());
  const std::vector<std::string> names = problem_->parameter_names();
  std::vector<double> r(problem_->num_residuals()), shifted(r.size());
  for (const auto& x : Points(2)) {
    ASSERT_TRUE(problem_->Residuals(x, r));
    for (size_t j = 0; j < periods.size(); ++j) {
      EXPECT_EQ(periods[j] > 0, names[j].rfind("phi", 0) == 0) << names[j];
      if (periods[j] == 0) continue;
      std::vector<double> y = x;
      y[j] -= periods[j];
      ASSERT_TRUE(problem_->Residuals(y, shifted));
      ExpectClose(shifted, r, 1e-9, names[j].c_str());
    }
  }
}

TEST_P(ProblemConformance, ResidualJacobianMatchesCentralDifferences) {
  const int m = problem_->num_residuals(), n = problem_->num_parameters();
  for (const auto& x : Points(3)) {
    std::vector<double> r(m), jac(static_cast<size_t>(m) * n), r0(m);
    ASSERT_TRUE(problem_->Jacobian(x, r, jac));
    ASSERT_TRUE(problem_->Residuals(x, r0));
    ExpectClose(r, r0, 1e-12, "the Jacobian's residuals against Residuals'");
    const auto fd = CentralDifferences(
        [&](std::span<const double> p, std::span<double> out) { problem_->Residuals(p, out); }, x, m);
    ExpectClose(jac, fd, 1e-6, "dr/dtheta");
  }
}

TEST_P(ProblemConformance, ConstraintsAgreeWithTheReportAndTheirJacobian) {
  const int m = problem_->num_constraints(), n = problem_->num_parameters();
  for (const auto& x : Points(3)) {
    std::vector<double> c(m), c2(m), jac(static_cast<size_t>(m) * n);
    double ft = 0, ft2 = 0;
    ASSERT_TRUE(problem_->Constraints(x, c, &ft));
    ASSERT_TRUE(problem_->ConstraintJacobian(x, c2, jac, &ft2));
    EXPECT_EQ(c, c2);
    EXPECT_DOUBLE_EQ(ft, problem_->Fitness(x));
    EXPECT_DOUBLE_EQ(ft2, ft);
    if (const auto* steering = dynamic_cast<const SteeringProblem*>(problem_.get())) {
      const TerminalReport rep = steering->Evaluate(x);  // c = (q - qd, q') at tf, joint by joint
      const int links = steering->links();
      for (int j = 0; j < links; ++j) {
        EXPECT_DOUBLE_EQ(c[j], rep.err_q[j]);
        EXPECT_DOUBLE_EQ(c[links + j], rep.dq[j]);
      }
    }
    const auto fd = CentralDifferences(
        [&](std::span<const double> p, std::span<double> out) { problem_->Constraints(p, out, nullptr); }, x, m);
    ExpectClose(jac, fd, 1e-6, "dc/dtheta");
  }
}

// The structural rows are independent wherever we look (and the dropped ones, for the Pendubot,
// dependent: L(tf) = L(0) = 0 ties q1'(tf) to q2'(tf)).
TEST_P(ProblemConformance, IndependentConstraintsAreIndependent) {
  const int m = problem_->num_constraints(), n = problem_->num_parameters();
  const std::vector<int> rows = problem_->independent_constraints();
  ASSERT_FALSE(rows.empty());
  for (int i : rows) ASSERT_TRUE(i >= 0 && i < m) << i;
  for (const auto& x : Points(3)) {
    std::vector<double> c(m), jac(static_cast<size_t>(m) * n), kept;
    ASSERT_TRUE(problem_->ConstraintJacobian(x, c, jac, nullptr));
    for (int i : rows)
      kept.insert(kept.end(), jac.begin() + static_cast<long>(i) * n, jac.begin() + static_cast<long>(i + 1) * n);
    EXPECT_EQ(IndependentRows(kept, static_cast<int>(rows.size()), n, 1e-6).size(), rows.size());
    if (static_cast<int>(rows.size()) < m) {
      EXPECT_EQ(IndependentRows(jac, m, n, 1e-6).size(), rows.size()) << "a dropped row is independent";
    }
  }
}

TEST_P(ProblemConformance, SegmentsChainToTheTerminalStateWithTheirJacobian) {
  const ShootingSegments* segments = problem_->segments();
  if (!segments) GTEST_SKIP() << "offers no shooting segments";
  const int s = segments->state_size(), n = problem_->num_parameters(), steps = segments->steps();
  const int mid = steps / 3;
  for (const auto& x : Points(2)) {
    std::vector<double> a(s), b(s), c(problem_->num_constraints());
    ASSERT_TRUE(segments->Segment(x, segments->initial_state(), 0, mid, a, {}));
    ASSERT_TRUE(segments->Segment(x, a, mid, steps, b, {}));
    ASSERT_TRUE(problem_->Constraints(x, c, nullptr));
    const std::vector<double> target = segments->target_state();
    for (int i = 0; i < s; ++i) EXPECT_NEAR(b[i] - target[i], c[i], 1e-12) << i;
    // The whole grid as one segment is the single-shooting rollout, bit for bit; an empty segment
    // leaves its start unchanged.
    std::vector<double> whole(s), same(s);
    ASSERT_TRUE(segments->Segment(x, segments->initial_state(), 0, steps, whole, {}));
    for (int i = 0; i < s; ++i) EXPECT_EQ(whole[i] - target[i], c[i]) << i;
    ASSERT_TRUE(segments->Segment(x, a, mid, mid, same, {}));
    EXPECT_EQ(same, a);
    // d end / d(theta, start) of the second segment.
    std::vector<double> jac(static_cast<size_t>(s) * (n + s)), end(s);
    ASSERT_TRUE(segments->Segment(x, a, mid, steps, end, jac));
    std::vector<double> z = x;
    z.insert(z.end(), a.begin(), a.end());
    const auto fd = CentralDifferences(
        [&](std::span<const double> p, std::span<double> out) {
          segments->Segment(p.first(n), p.subspan(n), mid, steps, out, {});
        },
        z, s);
    ExpectClose(jac, fd, 1e-6, "d end / d(theta, start)");
  }
  std::vector<double> end(s);
  EXPECT_THROW((void)segments->Segment(Points(1)[0], segments->initial_state(), 0, steps + 1, end, {}),
               std::invalid_argument);
}

TEST_P(ProblemConformance, NonFiniteThetaFailsCleanly) {
  std::vector<double> x = Points(1)[0];
  x[0] = std::nan("");
  std::vector<double> r(problem_->num_residuals()), c(problem_->num_constraints());
  EXPECT_EQ(problem_->Fitness(x), Problem::kFailureFitness);
  EXPECT_FALSE(problem_->Residuals(x, r));
  EXPECT_FALSE(problem_->Constraints(x, c, nullptr));
  EXPECT_FALSE(problem_->Evaluate(x).ok);
  EXPECT_FALSE(problem_->Verify(x).ok);
  EXPECT_EQ(problem_->parameter_names().size(), static_cast<size_t>(problem_->num_parameters()));
}

INSTANTIATE_TEST_SUITE_P(Every, ProblemConformance, ::testing::ValuesIn(Entries()),
                         [](const ::testing::TestParamInfo<Entry>& info) { return info.param.name; });

}  // namespace
}  // namespace pendubench
