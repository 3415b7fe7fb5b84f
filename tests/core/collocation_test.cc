// The Hermite-Simpson transcription checked against what it must get right: the analytic optimum
// of a double integrator, zero defects on exactly integrated trajectories (and fifth-order decay on
// the Pendubot's), the Jet Jacobian against central differences, and a Case A optimum that the
// CVODES reference confirms at eps0.
#include "core/collocation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "optimizers/collocation_ipopt.h"
#include "tests/core/test_cases.h"

namespace pendubench {
namespace {

// x'' = u as (x, v).
struct DoubleIntegrator {
  template <typename T>
  void operator()(const T* x, const T& u, T* dx) const {
    dx[0] = x[1];
    dx[1] = u;
  }
};

HermiteSimpson DoubleIntegratorTranscription(int intervals, double tf_s, CollocationObjective objective,
                                             double umax_nm = std::numeric_limits<double>::infinity()) {
  CollocationSpec spec;
  spec.intervals = intervals;
  spec.objective = objective;
  spec.tf_s = tf_s;
  spec.umax_nm = umax_nm;
  spec.start = {0.0, 0.0};
  spec.target = {1.0, 0.0};
  return HermiteSimpson(MakeDynamics(2, DoubleIntegrator{}), spec);
}

std::vector<double> LinearGuess(const HermiteSimpson& t, double tf_s) {
  return t.Pack([&](double time, double* x) { x[0] = time / tf_s, x[1] = 1.0 / tf_s; }, [](double) { return 0.0; },
                tf_s);
}

double MaxAbs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

TEST(Collocation, DoubleIntegratorReachesTheAnalyticMinimumEffort) {
  // Rest to rest over distance 1 in time T: u = 6/T^2 - 12 t/T^3, integral of u^2 = 12/T^3.
  for (double tf_s : {1.0, 2.5}) {
    const HermiteSimpson t = DoubleIntegratorTranscription(8, tf_s, CollocationObjective::kEffort);
    const CollocationSolution s = SolveCollocation(t, LinearGuess(t, tf_s), CollocationSolverOptions{});
    ASSERT_TRUE(s.converged) << s.status;
    const double exact = 12.0 / (tf_s * tf_s * tf_s);
    EXPECT_NEAR(s.objective / exact, 1.0, 1e-6) << "T = " << tf_s;
    EXPECT_LT(s.max_defect, 1e-9);
    // The optimal torque is linear, which the quadratic interpolant holds exactly.
    for (double time : {0.0, 0.3 * tf_s, 0.77 * tf_s})
      EXPECT_NEAR(t.Torque(s.z.data(), time), 6 / (tf_s * tf_s) - 12 * time / (tf_s * tf_s * tf_s), 1e-5);
  }
}

TEST(Collocation, DoubleIntegratorMinimumTimeIsBangBang) {
  // |u| <= 1 over distance 1: full push for T/2, full brake for T/2, T = 2. With a knot at T/2 the
  // piecewise-quadratic torque can switch exactly; the optimum can only be slower, never faster.
  const HermiteSimpson t = DoubleIntegratorTranscription(20, 3.0, CollocationObjective::kTime, 1.0);
  const CollocationSolution s = SolveCollocation(t, LinearGuess(t, 3.0), CollocationSolverOptions{});
  ASSERT_TRUE(s.converged) << s.status;
  EXPECT_GE(s.objective, 2.0 - 1e-8);
  EXPECT_NEAR(s.objective, 2.0, 1e-3);
  EXPECT_LE(t.PeakTorque(s.z.data()), 1.0 + 1e-12);
}

TEST(Collocation, DefectsVanishOnAnExactlyIntegratedTrajectory) {
  // u = 2 - 3 t: x = t^2 - t^3/2, v = 2 t - 3 t^2/2. A cubic state is integrated exactly by the scheme.
  const HermiteSimpson t = DoubleIntegratorTranscription(7, 1.3, CollocationObjective::kFeasible);
  const std::vector<double> z =
      t.Pack([](double s, double* x) { x[0] = s * s - s * s * s / 2, x[1] = 2 * s - 1.5 * s * s; },
             [](double s) { return 2 - 3 * s; }, 1.3);
  std::vector<double> c(t.num_constraints());
  ASSERT_TRUE(t.Defects(z.data(), c.data()));
  EXPECT_LT(MaxAbs(c), 1e-14);
}

TEST(Collocation, PendubotDefectsOfTheReferenceTrajectoryShrinkAtFifthOrder) {
  // The printed Case A torque integrated by CVODES, sampled at the knots: the local defects of the
  // scheme are O(h^5), so halving h divides them by about 32 (16 intervals are still too coarse
  // for that where q2 turns fastest).
  const Case c = LoadCase(testing::CasePath("case_a"));
  const Harmonics<double> h = c.layout.Expand(testing::PaperThetaCaseA().data());
  const double tf_s = 2 * M_PI / h.w;
  double previous = 0;
  for (int intervals : {32, 64}) {
    CollocationSpec spec;
    spec.intervals = intervals;
    spec.objective = CollocationObjective::kFeasible;
    spec.tf_s = tf_s;
    const HermiteSimpson t = PendubotTranscription(c, spec);
    const std::vector<double> z = FourierGuess(c, t, h, tf_s);
    std::vector<double> d(t.num_constraints());
    ASSERT_TRUE(t.Defects(z.data(), d.data()));
    const double worst = MaxAbs(d);
    if (previous > 0) {
      EXPECT_GT(previous / worst, 20.0) << previous << " -> " << worst;
      EXPECT_LT(worst, 1e-4);
    }
    previous = worst;
  }
}

TEST(Collocation, DefectJacobianMatchesCentralDifferences) {
  const Case c = LoadCase(testing::CasePath("case_a"));
  CollocationSpec spec;
  spec.intervals = 6;
  spec.objective = CollocationObjective::kTime;  // tf free: its column is checked too
  spec.tf_s = 1.4;
  spec.umax_nm = 10;
  const HermiteSimpson t = PendubotTranscription(c, spec);
  std::vector<double> z = StraightLineGuess(c, t, 1.4);
  for (size_t j = 0; j < z.size(); ++j) z[j] += 0.1 * std::sin(3.7 * j + 1.0);  // away from any symmetry
  const int nnz = t.jacobian_nonzeros();
  std::vector<int> rows(nnz), cols(nnz);
  std::vector<double> jac(nnz);
  t.JacobianStructure(rows.data(), cols.data());
  ASSERT_TRUE(t.DefectJacobian(z.data(), jac.data()));

  const int m = t.num_constraints(), nv = t.num_variables();
  std::vector<double> dense(static_cast<size_t>(m) * nv, 0.0);
  for (int e = 0; e < nnz; ++e) dense[static_cast<size_t>(rows[e]) * nv + cols[e]] += jac[e];
  std::vector<double> cp(m), cm(m);
  const double step = 1e-6;
  for (int j = 0; j < nv; ++j) {
    std::vector<double> zp = z, zm = z;
    zp[j] += step;
    zm[j] -= step;
    ASSERT_TRUE(t.Defects(zp.data(), cp.data()));
    ASSERT_TRUE(t.Defects(zm.data(), cm.data()));
    for (int i = 0; i < m; ++i) {
      const double fd = (cp[i] - cm[i]) / (2 * step);
      const double exact = dense[static_cast<size_t>(i) * nv + j];
      EXPECT_NEAR(exact, fd, 1e-7 * (1 + std::abs(fd))) << "row " << i << " column " << j;
    }
  }
}

TEST(Collocation, LagrangianHessianMatchesDifferencesOfTheGradient) {
  // objective_factor * grad f + J^T lambda, differenced, against the assembled Hessian (effort
  // objective: its quadratic part is added to the same blocks).
  const Case c = LoadCase(testing::CasePath("case_a"));
  CollocationSpec spec;
  spec.intervals = 5;
  spec.objective = CollocationObjective::kEffort;
  spec.tf_s = 1.3;
  const HermiteSimpson t = PendubotTranscription(c, spec);
  std::vector<double> z = StraightLineGuess(c, t, 1.3);
  for (size_t j = 0; j < z.size(); ++j) z[j] += 0.2 * std::cos(2.3 * j);
  const int nv = t.num_variables(), m = t.num_constraints();
  std::vector<double> lambda(m);
  for (int i = 0; i < m; ++i) lambda[i] = std::sin(1.1 * i + 0.5);
  const double sigma = 0.7;
  const int nnz_j = t.jacobian_nonzeros();
  std::vector<int> jr(nnz_j), jc(nnz_j);
  t.JacobianStructure(jr.data(), jc.data());
  auto lagrangian_gradient = [&](const std::vector<double>& x) {
    std::vector<double> g(nv), jac(nnz_j);
    t.ObjectiveGradient(x.data(), g.data());
    for (double& v : g) v *= sigma;
    EXPECT_TRUE(t.DefectJacobian(x.data(), jac.data()));
    for (int e = 0; e < nnz_j; ++e) g[jc[e]] += lambda[jr[e]] * jac[e];
    return g;
  };
  const int nnz = t.hessian_nonzeros();
  std::vector<int> hr(nnz), hc(nnz);
  std::vector<double> hv(nnz);
  t.HessianStructure(hr.data(), hc.data());
  ASSERT_TRUE(t.LagrangianHessian(z.data(), sigma, lambda.data(), hv.data()));
  std::vector<double> dense(static_cast<size_t>(nv) * nv, 0.0);
  for (int e = 0; e < nnz; ++e) {
    ASSERT_GE(hr[e], hc[e]);  // lower triangle
    dense[static_cast<size_t>(hr[e]) * nv + hc[e]] += hv[e];
  }
  for (int j = 0; j < nv; ++j) {
    std::vector<double> zp = z, zm = z;
    zp[j] += 1e-5;
    zm[j] -= 1e-5;
    const std::vector<double> gp = lagrangian_gradient(zp), gm = lagrangian_gradient(zm);
    for (int i = j; i < nv; ++i) {
      const double fd = (gp[i] - gm[i]) / 2e-5;
      EXPECT_NEAR(dense[static_cast<size_t>(i) * nv + j], fd, 1e-5 * (1 + std::abs(fd))) << i << ", " << j;
    }
  }
}

TEST(Collocation, ObjectiveGradientMatchesCentralDifferences) {
  const HermiteSimpson t = DoubleIntegratorTranscription(5, 1.7, CollocationObjective::kEffort);
  std::vector<double> z(t.num_variables());
  for (size_t j = 0; j < z.size(); ++j) z[j] = std::cos(1.3 * j);
  std::vector<double> g(z.size());
  t.ObjectiveGradient(z.data(), g.data());
  for (size_t j = 0; j < z.size(); ++j) {
    std::vector<double> zp = z, zm = z;
    zp[j] += 1e-6;
    zm[j] -= 1e-6;
    EXPECT_NEAR(g[j], (t.Objective(zp.data()) - t.Objective(zm.data())) / 2e-6, 1e-8) << j;
  }
}

TEST(Collocation, CaseAMinimumEffortIsVerifiedByTheReferenceAtEps0) {
  // The straight line solved on 25 intervals, its interpolants the start on 100 (at 40 the scheme's
  // own error still leaves ft near 1e-9).
  const Case c = LoadCase(testing::CasePath("case_a"));
  CollocationSpec spec;
  spec.objective = CollocationObjective::kEffort;
  spec.tf_s = 1.3749;
  spec.intervals = 25;
  const HermiteSimpson coarse = PendubotTranscription(c, spec);
  const CollocationSolution first =
      SolveCollocation(coarse, StraightLineGuess(c, coarse, spec.tf_s), CollocationSolverOptions{});
  ASSERT_TRUE(first.converged) << first.status;
  spec.intervals = 100;
  const HermiteSimpson t = PendubotTranscription(c, spec);
  const std::vector<double> guess =
      t.Pack([&](double time, double* x) { coarse.StateAt(first.z.data(), time, x); },
             [&](double time) { return coarse.Torque(first.z.data(), std::min(time, std::nextafter(spec.tf_s, 0.0))); },
             spec.tf_s);
  const CollocationSolution s = SolveCollocation(t, guess, CollocationSolverOptions{});
  ASSERT_TRUE(s.converged) << s.status;
  EXPECT_NEAR(s.objective / first.objective, 1.0, 1e-3);  // the mesh barely moves the optimum
  const CollocationCheck check = VerifyCollocation(c, t, s.z, 0.0, ReferenceOptions{});
  ASSERT_TRUE(check.report.ok) << check.report.message;
  EXPECT_LE(check.report.ft, c.eps0);
  EXPECT_NEAR(check.report.tf_s, 1.3749, 1e-15);
  EXPECT_NEAR(check.report.effort, s.objective, 1e-12 * s.objective);
  // Below the printed Fourier torque (eq. 24, tf = 2 pi / 4.57 = 1.3749 s; it misses the target
  // slightly): (pi / w) sum A_i^2, about 35 N^2 m^2 s.
  const Harmonics<double> h = c.layout.Expand(testing::PaperThetaCaseA().data());
  double fourier = 0;
  for (int i = 0; i < h.d; ++i) fourier += M_PI / h.w * h.a[i] * h.a[i];
  EXPECT_LT(s.objective, fourier);
}

}  // namespace
}  // namespace pendubench
