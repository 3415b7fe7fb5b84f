#include "core/batch.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/objective.h"
#include "core/parallel.h"
#include "core/problem.h"
#include "core/random.h"
#include "tests/core/test_cases.h"

namespace pendubench {
namespace {

const SimdPath kPaths[] = {SimdPath::kScalar, SimdPath::kAvx2, SimdPath::kAvx512};

// Uniform points of Case A's box: harmonics and the scalar terminal state of each.
struct Points {
  std::vector<std::vector<double>> thetas;
  std::vector<Harmonics<double>> h;
  std::vector<State<double>> scalar;
};

Points CaseAPoints(const SteeringProblem& p, int count) {
  Points pts;
  for (int i = 0; i < count; ++i) {
    pts.thetas.push_back(DrawUniformStart(1000 + i, p.bounds()));
    pts.h.push_back(p.HarmonicsOf(pts.thetas.back()));
    pts.scalar.push_back(Rollout<DefaultScheme>(p.model(), TimeGrid(DefaultScheme{}, p.steps(), pts.h.back().d),
                                                pts.h.back(), p.problem_case().start));
  }
  return pts;
}

bool Close(double a, double b) { return std::abs(a - b) <= 1e-12 * std::abs(b); }

class BatchPathTest : public ::testing::TestWithParam<SimdPath> {};

// Each lane's terminal state agrees with the scalar rollout to 1e-12 relative in every component,
// for a count that is not a multiple of the lane width (the padded last batch).
TEST_P(BatchPathTest, EveryLaneMatchesScalarRollout) {
  if (!SimdPathSupported(GetParam())) GTEST_SKIP() << ToString(GetParam()) << " not supported here";
  const SteeringProblem p(testing::LoadNamedCase("case_a"));
  const Points pts = CaseAPoints(p, 61);
  const TimeGrid grid(DefaultScheme{}, p.steps(), pts.h[0].d);
  std::vector<State<double>> out(pts.h.size());
  BatchTerminalStates(GetParam(), p.model(), grid, pts.h, p.problem_case().start, out);
  int bitwise = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    const State<double>& a = out[i];
    const State<double>& b = pts.scalar[i];
    EXPECT_TRUE(Close(a.q1, b.q1) && Close(a.q2, b.q2) && Close(a.dq1, b.dq1) && Close(a.dq2, b.dq2))
        << "point " << i << ": q1 " << a.q1 << " vs " << b.q1 << ", q2 " << a.q2 << " vs " << b.q2 << ", dq1 " << a.dq1
        << " vs " << b.dq1 << ", dq2 " << a.dq2 << " vs " << b.dq2;
    bitwise += a.q1 == b.q1 && a.q2 == b.q2 && a.dq1 == b.dq1 && a.dq2 == b.dq2;
  }
  // The lanes do the scalar's operations in its order (core/batch_lanes.h), so they agree exactly.
  EXPECT_EQ(bitwise, static_cast<int>(out.size()));
}

// A lane's result does not depend on its neighbours: the same point alone and inside a batch.
TEST_P(BatchPathTest, LaneIndependentOfNeighbours) {
  if (!SimdPathSupported(GetParam())) GTEST_SKIP() << ToString(GetParam()) << " not supported here";
  const SteeringProblem p(testing::LoadNamedCase("case_a"));
  const Points pts = CaseAPoints(p, 9);
  const TimeGrid grid(DefaultScheme{}, p.steps(), pts.h[0].d);
  std::vector<State<double>> all(pts.h.size());
  BatchTerminalStates(GetParam(), p.model(), grid, pts.h, p.problem_case().start, all);
  for (size_t i = 0; i < pts.h.size(); ++i) {
    State<double> one;
    BatchTerminalStates(GetParam(), p.model(), grid, std::span(&pts.h[i], 1), p.problem_case().start,
                        std::span(&one, 1));
    EXPECT_EQ(one.q1, all[i].q1);
    EXPECT_EQ(one.dq2, all[i].dq2);
  }
}

INSTANTIATE_TEST_SUITE_P(Paths, BatchPathTest, ::testing::ValuesIn(kPaths),
                         [](const auto& info) { return std::string(ToString(info.param)); });

TEST(BatchTest, RejectsMismatchedSizesAndGrids) {
  const SteeringProblem p(testing::LoadNamedCase("case_a"));
  const Points pts = CaseAPoints(p, 2);
  std::vector<State<double>> out(1);
  const TimeGrid grid(DefaultScheme{}, p.steps(), pts.h[0].d);
  EXPECT_THROW(BatchTerminalStates(SimdPath::kScalar, p.model(), grid, pts.h, {}, out), std::invalid_argument);
  const TimeGrid rk4(p.steps(), pts.h[0].d);
  out.resize(2);
  EXPECT_THROW(BatchTerminalStates(SimdPath::kScalar, p.model(), rk4, pts.h, {}, out), std::invalid_argument);
}

// SteeringProblem::FitnessBatch equals Fitness point by point, failures included (a non-finite
// parameter and w <= 0 outside the box).
TEST(BatchTest, ProblemFitnessBatchEqualsFitness) {
  const SteeringProblem p(testing::LoadNamedCase("case_a"));
  Points pts = CaseAPoints(p, 19);
  pts.thetas[3][1] = NAN;
  pts.thetas[7][0] = -1.0;
  pts.thetas.push_back(testing::PaperThetaCaseA());
  for (SimdPath path : kPaths) {
    if (!SimdPathSupported(path)) continue;
    std::vector<double> ft(pts.thetas.size());
    p.FitnessBatch(pts.thetas, ft, path);
    for (size_t i = 0; i < ft.size(); ++i)
      EXPECT_EQ(ft[i], p.Fitness(pts.thetas[i])) << ToString(path) << " point " << i;
    EXPECT_EQ(ft[3], Problem::kFailureFitness);
    EXPECT_EQ(ft[7], Problem::kFailureFitness);
    EXPECT_LT(ft.back(), 1e-2);  // the paper's printed solution lands near the target
  }
}

// EvaluateBatch gives the same numbers, counts and best point serially, on a pool, and point by
// point through Evaluate.
TEST(BatchTest, EvaluateBatchIndependentOfThreadsAndWidth) {
  const SteeringProblem p(testing::LoadNamedCase("case_a"));
  const Points pts = CaseAPoints(p, 43);
  std::vector<double> serial(pts.thetas.size()), pooled(pts.thetas.size());
  Objective a(p, {});
  a.EvaluateBatch(pts.thetas, serial);
  ThreadPool pool(2);
  Objective b(p, {}, &pool);
  b.EvaluateBatch(pts.thetas, pooled);
  Objective c(p, {});
  for (size_t i = 0; i < pts.thetas.size(); ++i) {
    EXPECT_EQ(serial[i], pooled[i]);
    EXPECT_EQ(serial[i], c.Evaluate(pts.thetas[i]));
  }
  EXPECT_EQ(a.rollouts(), 43);
  EXPECT_EQ(b.rollouts(), 43);
  EXPECT_EQ(a.best_theta(), b.best_theta());
  EXPECT_EQ(a.best_theta(), c.best_theta());
  EXPECT_EQ(a.trace().size(), c.trace().size());
}

}  // namespace
}  // namespace pendubench
