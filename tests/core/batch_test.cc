#include "core/batch.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "core/case.h"
#include "core/chain_problem.h"

#include "core/objective.h"
#include "core/parallel.h"
#include "core/problem.h"
#include "core/random.h"
#include "tests/core/test_cases.h"

namespace pendubench {
namespace {

const SimdPath kPaths[] = {SimdPath::kScalar, SimdPath::kAvx2, SimdPath::kAvx512};

class BatchPathTest : public ::testing::TestWithParam<SimdPath> {};

INSTANTIATE_TEST_SUITE_P(Paths, BatchPathTest, ::testing::ValuesIn(kPaths),
                         [](const auto& info) { return std::string(ToString(info.param)); });

bool Close(double a, double b) { return std::abs(a - b) <= 1e-12 * std::abs(b); }

// Uniform points of a problem's box.
std::vector<std::vector<double>> UniformPoints(const SteeringProblem& p, int count, uint64_t first_seed) {
  std::vector<std::vector<double>> thetas;
  for (int i = 0; i < count; ++i) thetas.push_back(DrawUniformStart(first_seed + i, p.bounds()));
  return thetas;
}

// SteeringProblem::FitnessBatch equals Fitness point by point, failures included (a non-finite
// parameter and w <= 0 outside the box).
TEST(BatchTest, ProblemFitnessBatchEqualsFitness) {
  const SteeringProblem p(testing::LoadNamedCase("case_a"));
  std::vector<std::vector<double>> thetas = UniformPoints(p, 61, 1000);
  thetas[3][1] = NAN;
  thetas[7][0] = -1.0;
  thetas.push_back(testing::PaperThetaCaseA());
  for (SimdPath path : kPaths) {
    if (!SimdPathSupported(path)) continue;
    std::vector<double> ft(thetas.size());
    p.FitnessBatch(thetas, ft, path);
    for (size_t i = 0; i < ft.size(); ++i) EXPECT_EQ(ft[i], p.Fitness(thetas[i])) << ToString(path) << " point " << i;
    EXPECT_EQ(ft[3], Problem::kFailureFitness);
    EXPECT_EQ(ft[7], Problem::kFailureFitness);
    EXPECT_LT(ft.back(), 1e-2);  // the paper's printed solution lands near the target
  }
}

// EvaluateBatch gives the same numbers, counts and best point serially, on a pool, and point by
// point through Evaluate.
TEST(BatchTest, EvaluateBatchIndependentOfThreadsAndWidth) {
  const SteeringProblem p(testing::LoadNamedCase("case_a"));
  struct {
    std::vector<std::vector<double>> thetas;
  } pts{UniformPoints(p, 43, 1000)};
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

// ---- n-link chains ----

// A rest-to-rest chain of `links` uniform rods with the given 1-based passive joints (the pattern of
// experiments/cases/four_link_passive_third.toml), for the sizes no committed case has.
Case UniformChain(int links, const std::vector<int>& passive) {
  std::ostringstream s;
  s << "name = \"chain" << links << "\"\n[model]\npassive = [";
  for (size_t i = 0; i < passive.size(); ++i) s << (i ? ", " : "") << passive[i];
  s << "]\n";
  for (int k = 0; k < links; ++k)
    s << "[[model.links]]\nm = 1.0\nL = 1.0\nLc = 0.5\nI = 0.3333333333333333\ninertia_about = \"joint\"\n";
  s << "[start]\nq = [";
  for (int k = 0; k < links; ++k) s << (k ? ", " : "") << 0.0;
  s << "]\n[target]\nq = [";
  for (int k = 0; k < links; ++k) s << (k ? ", " : "") << (k % 2 ? -0.5 : 0.5);
  s << "]\n[controller]\nharmonics = 3\nw = [2.0, 10.0]\namplitude = [-10.0, 10.0]\nphase = [0.0, 6.283185307179586]\n"
       "[fitness]\nbeta = 0.001\neps0 = 1e-10\n";
  return ParseCase(toml::parse(s.str()), "chain" + std::to_string(links) + ".toml");
}

std::vector<Case> ChainCases() {
  std::vector<Case> cases;
  for (const char* name : {"case_a", "case_b", "three_link_passive_last", "three_link_passive_middle",
                           "three_link_passive_first", "four_link_passive_third"})
    cases.push_back(testing::LoadNamedCase(name));
  cases.push_back(UniformChain(5, {2, 5}));
  cases.push_back(UniformChain(6, {1, 4}));
  return cases;
}

// Every lane of a batch equals the scalar rollout in every state, to 1e-12 relative and in fact to
// the bit, for every committed case (the paper's two links and the chains) and for 5 and 6 links, including a
// padded last batch, points outside the box (w = 2 x its upper bound, amplitudes 3 x theirs) and
// points that fail (a NaN, w <= 0, a divergent rollout): FitnessBatch equals Fitness point by point
// on every path.
TEST_P(BatchPathTest, ChainLanesMatchScalarRollout) {
  if (!SimdPathSupported(GetParam())) GTEST_SKIP() << ToString(GetParam()) << " not supported here";
  for (const Case& c : ChainCases()) {
    SCOPED_TRACE(c.name);
    const SteeringProblem p(c);
    const int links = p.links();
    std::vector<std::vector<double>> thetas;
    for (int i = 0; i < 21; ++i) thetas.push_back(DrawUniformStart(2000 + i, p.bounds()));
    for (double& v : thetas[5]) v *= 3.0;
    thetas[6][0] = 20.0;
    thetas[9][2] = NAN;
    thetas[11][0] = -1.0;
    std::vector<double> ft(thetas.size());
    p.FitnessBatch(thetas, ft, GetParam());
    std::vector<double> x(2 * links), y;
    int bitwise = 0, compared = 0;
    for (size_t i = 0; i < thetas.size(); ++i) {
      EXPECT_EQ(ft[i], p.Fitness(thetas[i])) << "point " << i;
      if (i == 9 || i == 11) {
        EXPECT_EQ(ft[i], Problem::kFailureFitness);
        continue;
      }
      // The terminal state itself, through a batch of one point (lanes do not see their neighbours).
      if (!p.Terminal(thetas[i], x)) {  // the fast integrator diverged (a violent point)
        EXPECT_EQ(ft[i], Problem::kFailureFitness);
        continue;
      }
      const JointHarmonics<double> h = c.layout.ExpandJoints(thetas[i].data());
      y.assign(2 * links, 0.0);
      if (GetParam() != SimdPath::kScalar) {
        const auto lane = [&]<int N>(std::integral_constant<int, N>) {
          ChainState<double, N> x0, out;
          for (int j = 0; j < N; ++j) {
            x0.q[j] = c.start_q[j];
            x0.dq[j] = c.start_dq[j];
          }
          BatchTerminalStates<N>(GetParam(), ChainModel<N>(c.model),
                                 TimeGrid(DefaultScheme{}, p.steps(), c.layout.harmonics()), std::span(&h, 1), x0,
                                 std::span(&out, 1));
          for (int j = 0; j < N; ++j) {
            y[j] = out.q[j];
            y[N + j] = out.dq[j];
          }
        };
        switch (links) {
          case 2: lane(std::integral_constant<int, 2>{}); break;
          case 3: lane(std::integral_constant<int, 3>{}); break;
          case 4: lane(std::integral_constant<int, 4>{}); break;
          case 5: lane(std::integral_constant<int, 5>{}); break;
          case 6: lane(std::integral_constant<int, 6>{}); break;
          default: FAIL() << links << " links";
        }
        bool close = true, same = true;
        for (int k = 0; k < 2 * links; ++k) {
          close = close && Close(y[k], x[k]);
          same = same && y[k] == x[k];
        }
        EXPECT_TRUE(close) << "point " << i;
        bitwise += same;
        ++compared;
      }
    }
    EXPECT_EQ(bitwise, compared);
    if (GetParam() != SimdPath::kScalar) {
      EXPECT_GE(compared, 15);  // most of the 21 points are compared
    }
  }
}

// ConstraintsBatch gives Constraints' c and ft point by point, to the bit, on every path and every
// committed case (two links and the chains), failures included (NaN constraints, kFailureFitness).
TEST_P(BatchPathTest, ConstraintsBatchEqualsConstraints) {
  if (!SimdPathSupported(GetParam())) GTEST_SKIP() << ToString(GetParam()) << " not supported here";
  for (const Case& c : ChainCases()) {
    SCOPED_TRACE(c.name);
    const SteeringProblem p(c);
    const size_t m = static_cast<size_t>(p.num_constraints());
    std::vector<std::vector<double>> thetas;
    for (int i = 0; i < 19; ++i) thetas.push_back(DrawUniformStart(3000 + i, p.bounds()));
    thetas[4][2] = NAN;
    thetas[8][0] = -1.0;
    std::vector<double> c_batch(m * thetas.size()), ft(thetas.size()), one(m);
    p.ConstraintsBatch(thetas, c_batch, ft, GetParam());
    for (size_t i = 0; i < thetas.size(); ++i) {
      double ft_one = 0;
      const bool ok = p.Constraints(thetas[i], one, &ft_one);
      EXPECT_EQ(ft[i], ok ? ft_one : Problem::kFailureFitness) << "point " << i;
      EXPECT_EQ(ft[i], p.Fitness(thetas[i])) << "point " << i;
      for (size_t r = 0; r < m; ++r) {
        if (ok) {
          EXPECT_EQ(c_batch[i * m + r], one[r]) << "point " << i << " row " << r;
        } else {
          EXPECT_TRUE(std::isnan(c_batch[i * m + r])) << "point " << i << " row " << r;
        }
      }
    }
    EXPECT_EQ(ft[4], Problem::kFailureFitness);
    EXPECT_EQ(ft[8], Problem::kFailureFitness);
    std::vector<double> short_c(m);
    EXPECT_THROW(p.ConstraintsBatch(thetas, short_c, ft, GetParam()), std::invalid_argument);
  }
}

// Objective::ConstraintsBatch: the same numbers, counts and best point serially, on a pool, and point
// by point through Constraints.
TEST(BatchTest, ObjectiveConstraintsBatchIndependentOfThreads) {
  const SteeringProblem p(testing::LoadNamedCase("case_a"));
  const std::vector<std::vector<double>> thetas = UniformPoints(p, 37, 500);
  const size_t m = static_cast<size_t>(p.num_constraints());
  std::vector<double> c_serial(m * thetas.size()), c_pooled(c_serial.size()), ft_serial(thetas.size()),
      ft_pooled(thetas.size()), one(m);
  Objective a(p, {});
  a.ConstraintsBatch(thetas, c_serial, ft_serial);
  ThreadPool pool(2);
  Objective b(p, {}, &pool);
  b.ConstraintsBatch(thetas, c_pooled, ft_pooled);
  Objective c(p, {});
  for (size_t i = 0; i < thetas.size(); ++i) {
    ASSERT_TRUE(c.Constraints(thetas[i], one));
    for (size_t r = 0; r < m; ++r) EXPECT_EQ(c_serial[i * m + r], one[r]) << i;
  }
  EXPECT_EQ(c_serial, c_pooled);
  EXPECT_EQ(ft_serial, ft_pooled);
  EXPECT_EQ(a.rollouts(), 37);
  EXPECT_EQ(b.rollouts(), 37);
  EXPECT_EQ(a.best_theta(), b.best_theta());
  EXPECT_EQ(a.best_theta(), c.best_theta());
  EXPECT_EQ(a.best_ft(), c.best_ft());
}

TEST(BatchTest, BatchRejectsTheScalarPathAndMismatches) {
  const Case c = testing::LoadNamedCase("three_link_passive_middle");
  const ChainModel<3> model(c.model);
  const TimeGrid grid(DefaultScheme{}, 80, c.layout.harmonics());
  std::vector<JointHarmonics<double>> h(2,
                                        c.layout.ExpandJoints(DrawUniformStart(1, SteeringProblem(c).bounds()).data()));
  std::vector<ChainState<double, 3>> out(2);
  EXPECT_THROW(BatchTerminalStates<3>(SimdPath::kScalar, model, grid, h, {}, out), std::invalid_argument);
  const SimdPath best = BestSimdPath();
  if (best == SimdPath::kScalar) return;
  out.resize(1);
  EXPECT_THROW(BatchTerminalStates<3>(best, model, grid, h, {}, out), std::invalid_argument);
  out.resize(2);
  const TimeGrid other(DefaultScheme{}, 80, c.layout.harmonics() + 1);
  EXPECT_THROW(BatchTerminalStates<3>(best, model, other, h, {}, out), std::invalid_argument);
}

// Objective::EvaluateBatch over a chain: the same numbers and counts as point by point.
TEST(BatchTest, ChainEvaluateBatchEqualsEvaluate) {
  const SteeringProblem p(testing::LoadNamedCase("four_link_passive_third"));
  std::vector<std::vector<double>> thetas;
  for (int i = 0; i < 19; ++i) thetas.push_back(DrawUniformStart(3000 + i, p.bounds()));
  std::vector<double> batched(thetas.size());
  Objective a(p, {}), b(p, {});
  a.EvaluateBatch(thetas, batched);
  for (size_t i = 0; i < thetas.size(); ++i) EXPECT_EQ(batched[i], b.Evaluate(thetas[i]));
  EXPECT_EQ(a.rollouts(), b.rollouts());
  EXPECT_EQ(a.best_theta(), b.best_theta());
  EXPECT_GE(p.batch_lanes(), 1);
}

// ---- the tangent rollout in SIMD lanes: the same bits as the ceres::Jet rollout ----

// Equal to the bit (NaN payloads too): the derivatives are compared as their IEEE patterns.
void ExpectSameBits(std::span<const double> lanes, std::span<const double> jets, const std::string& what) {
  ASSERT_EQ(lanes.size(), jets.size()) << what;
  for (size_t i = 0; i < lanes.size(); ++i)
    EXPECT_EQ(std::bit_cast<uint64_t>(lanes[i]), std::bit_cast<uint64_t>(jets[i]))
        << what << " entry " << i << ": " << lanes[i] << " vs " << jets[i];
}

// Jacobian, ConstraintJacobian and Segment (the whole period and a middle range, from the case's
// start and from a moved one) of `lanes` equal `jets`' to the bit at theta. True when the Jacobian
// succeeded (the comparison was of numbers, not of NaN fills).
bool ExpectTangentsEqual(const SteeringProblem& lanes, const SteeringProblem& jets, std::span<const double> theta,
                         const std::string& what) {
  const int m = lanes.num_residuals(), n = lanes.num_parameters(), s = lanes.state_size();
  std::vector<double> r1(m), r2(m), j1(m * n), j2(m * n);
  const bool ok = lanes.Jacobian(theta, r1, j1);
  EXPECT_EQ(ok, jets.Jacobian(theta, r2, j2)) << what;
  ExpectSameBits(r1, r2, what + " residuals");
  ExpectSameBits(j1, j2, what + " Jacobian");
  double f1 = 0, f2 = 0;
  EXPECT_EQ(lanes.ConstraintJacobian(theta, r1, j1, &f1), jets.ConstraintJacobian(theta, r2, j2, &f2)) << what;
  ExpectSameBits(r1, r2, what + " constraints");
  ExpectSameBits(j1, j2, what + " constraint Jacobian");
  EXPECT_EQ(std::bit_cast<uint64_t>(f1), std::bit_cast<uint64_t>(f2)) << what;
  std::vector<double> start = lanes.segments()->initial_state(), moved = start;
  for (int i = 0; i < s; ++i) moved[i] += 0.1 * std::sin(1.0 + i);
  const int steps = lanes.steps();
  for (const auto& x0 : {start, moved})
    for (const auto& [b, e] : {std::pair{0, steps}, std::pair{steps / 8, steps / 2}}) {
      std::vector<double> e1(s), e2(s), d1(s * (n + s)), d2(s * (n + s));
      EXPECT_EQ(lanes.segments()->Segment(theta, x0, b, e, e1, d1), jets.segments()->Segment(theta, x0, b, e, e2, d2));
      const std::string seg = what + " segment [" + std::to_string(b) + ", " + std::to_string(e) + ")";
      ExpectSameBits(e1, e2, seg + " end");
      ExpectSameBits(d1, d2, seg + " Jacobian");
    }
  return ok;
}

// Every committed case file (experiments/cases/, the sensitivity variants too), at its box's
// midpoint and at uniform points of its box (Case A also at the paper's printed solution), on
// every SIMD path this CPU runs.
TEST(BatchTest, TangentLanesEqualJetsOnEveryCommittedCase) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry :
       std::filesystem::recursive_directory_iterator(std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/cases"))
    if (entry.path().extension() == ".toml") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 8u);
  int compared = 0;
  for (const auto& file : files) {
    const Case c = LoadCase(file.string());
    const SteeringProblem jets(c, SimdPath::kScalar);
    for (SimdPath path : {SimdPath::kAvx2, SimdPath::kAvx512}) {
      if (!SimdPathSupported(path)) continue;
      const SteeringProblem lanes(c, path);
      std::vector<std::vector<double>> thetas{jets.layout().midpoint()};
      for (int i = 0; i < 6; ++i) thetas.push_back(DrawUniformStart(500 + i, jets.bounds()));
      if (file.stem() == "case_a") thetas.push_back(testing::PaperThetaCaseA());
      for (size_t i = 0; i < thetas.size(); ++i)
        compared += ExpectTangentsEqual(
            lanes, jets, thetas[i], file.filename().string() + " " + ToString(path) + " point " + std::to_string(i));
    }
  }
  if (BestSimdPath() != SimdPath::kScalar) {
    EXPECT_GE(compared, 6 * static_cast<int>(files.size()));  // most points roll out to a Jacobian
  }
}

// Every pass layout: Case A with D harmonics (2 D free parameters, + 4 start directions in a
// segment) from one narrow pass to several wide ones, and a three-link chain with many directions;
// failures (a non-finite parameter, w <= 0) alike.
TEST(BatchTest, TangentLanesEqualJetsForEveryPassLayout) {
  std::vector<Case> cases;
  for (int d : {1, 2, 3, 4, 5, 6, 8, 16}) {
    Case c = testing::LoadNamedCase("case_a");
    c.layout = ControllerLayout::Paper(d, 2.0, 10.0, 2.0);
    cases.push_back(c);
  }
  for (int d : {1, 5, 8}) {
    Case c = testing::LoadNamedCase("three_link_passive_middle");
    std::vector<ParameterSpec> full = c.layout.parameters();
    const ParameterSpec w = full[0], a = full[1], phi = full.back();  // free entries
    std::vector<ParameterSpec> spec{w};
    for (int s = 0; s < c.layout.num_series(); ++s) {
      for (int i = 0; i < d; ++i) spec.push_back(a);
      for (int i = 0; i < d; ++i) spec.push_back(phi);
    }
    std::vector<std::string> names = ControllerLayout::ParameterNames(d, c.layout.active_joints());
    for (size_t k = 0; k < spec.size(); ++k) spec[k].name = names[k];
    c.layout = ControllerLayout(spec, c.layout.active_joints());
    cases.push_back(c);
  }
  for (const Case& c : cases) {
    const SteeringProblem jets(c, SimdPath::kScalar);
    const std::string name = c.links() == 2 ? "case_a D " : "three_link D ";
    for (SimdPath path : {SimdPath::kAvx2, SimdPath::kAvx512}) {
      if (!SimdPathSupported(path)) continue;
      const SteeringProblem lanes(c, path);
      for (int i = 0; i < 3; ++i) {
        std::vector<double> theta = DrawUniformStart(900 + i, jets.bounds());
        EXPECT_TRUE(ExpectTangentsEqual(
            lanes, jets, theta,
            name + std::to_string(c.layout.harmonics()) + " " + ToString(path) + " " + std::to_string(i)));
      }
      std::vector<double> bad = DrawUniformStart(7, jets.bounds());
      bad[1] = NAN;
      EXPECT_FALSE(ExpectTangentsEqual(lanes, jets, bad, name + "NaN"));
      bad[1] = 0.5;
      bad[0] = -1.0;
      EXPECT_FALSE(ExpectTangentsEqual(lanes, jets, bad, name + "w < 0"));
    }
  }
}

// BatchTangentStates refuses the scalar path and a dx of the wrong size.
TEST(BatchTest, TangentStatesRefuseBadInput) {
  const Case c = testing::LoadNamedCase("case_a");
  const ChainModel<2> model(c.model);
  const TimeGrid grid(DefaultScheme{}, 80, c.layout.harmonics());
  std::vector<double> theta = testing::PaperThetaCaseA();
  std::vector<Seeded> th;
  for (size_t j = 0; j < theta.size(); ++j) th.emplace_back(theta[j], static_cast<int>(j));
  const JointHarmonics<Seeded> h = c.layout.ExpandJoints(th.data());
  ChainState<Seeded, 2> x0;
  ChainState<double, 2> x;
  std::vector<double> dx(4 * theta.size());
  EXPECT_THROW(BatchTangentStates<2>(SimdPath::kScalar, model, grid, h, x0, 8, 0, 80, &x, dx), std::invalid_argument);
  const SimdPath best = BestSimdPath();
  if (best == SimdPath::kScalar) return;
  EXPECT_THROW(BatchTangentStates<2>(best, model, grid, h, x0, 7, 0, 80, &x, dx), std::invalid_argument);
  EXPECT_TRUE(BatchTangentStates<2>(best, model, grid, h, x0, 8, 0, 80, &x, dx));
}

}  // namespace
}  // namespace pendubench
