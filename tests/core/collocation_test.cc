// The Hermite-Simpson transcription checked against what it must get right: the analytic optimum
// of a double integrator, zero defects on exactly integrated trajectories (and fifth-order decay on
// the Pendubot's and a chain's reference trajectories), the Jet Jacobian and the Lagrangian Hessian
// against central differences for two- to four-link chains (the time objective's effort
// regularisation included), the chattering measures, the chain dynamics against ChainModel and
// the Pendubot's closed form, Case A and three-link optima that the CVODES reference (BDF and
// Adams) confirms at eps0, and the shooting polish that makes a coarse chain solution verify.
#include "core/collocation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "experiments/io/theta_input.h"
#include "optimizers/collocation_ipopt.h"
#include "tests/core/test_cases.h"

namespace pendubench {
namespace {

// x'' = u as (x, v).
struct DoubleIntegrator {
  template <typename T>
  void operator()(const T* x, const T* u, T* dx) const {
    dx[0] = x[1];
    dx[1] = u[0];
  }
};

// The inputs optimal.cc's adapter takes from a case: the chain (the Pendubot is two links),
// start and target states (target at rest) and beta per joint.
struct CollocationCase {
  ChainParams chain;
  std::vector<double> start, target, beta;
  double eps0 = 0;
};

CollocationCase CollocationCaseOf(const Case& c) {
  CollocationCase out;
  out.eps0 = c.eps0;
  out.chain = c.model;
  out.start = c.start_q;
  out.start.insert(out.start.end(), c.start_dq.begin(), c.start_dq.end());
  out.target = c.target_q;
  out.target.resize(2 * c.target_q.size(), 0.0);
  out.beta = c.beta;
  return out;
}

HermiteSimpson Transcribe(const CollocationCase& c, CollocationSpec spec) {
  spec.start = c.start;
  spec.target = c.target;
  return ChainTranscription(c.chain, std::move(spec));
}

HermiteSimpson DoubleIntegratorTranscription(int intervals, double tf_s, CollocationObjective objective,
                                             double umax_nm = std::numeric_limits<double>::infinity()) {
  CollocationSpec spec;
  spec.intervals = intervals;
  spec.objective = objective;
  spec.tf_s = tf_s;
  spec.umax_nm = umax_nm;
  spec.start = {0.0, 0.0};
  spec.target = {1.0, 0.0};
  return HermiteSimpson(MakeDynamics(2, 1, DoubleIntegrator{}), spec);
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
    const HermiteSimpson t = Transcribe(CollocationCaseOf(c), spec);
    const std::vector<double> z =
        ChainFourierGuess(c.model, t, c.layout.ExpandJoints(testing::PaperThetaCaseA().data()), tf_s);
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

// The assembled Jet Jacobian against central differences of the defects, every entry (positions
// outside the structure must be zero).
void ExpectJacobianMatchesDifferences(const HermiteSimpson& t, const std::vector<double>& z) {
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
      ASSERT_NEAR(exact, fd, 1e-7 * (1 + std::abs(fd))) << "row " << i << " column " << j;
    }
  }
}

// A straight-line guess moved off any symmetry.
std::vector<double> PerturbedGuess(const CollocationCase& c, const HermiteSimpson& t, double tf_s, double size) {
  std::vector<double> z = ChainStraightLineGuess(c.chain, t, tf_s);
  for (size_t j = 0; j < z.size(); ++j) z[j] += size * std::sin(3.7 * j + 1.0);
  return z;
}

TEST(Collocation, DefectJacobianMatchesCentralDifferences) {
  // tf free (time objective): its column is checked too. Case A (one control), three links with
  // joint 2 passive (two controls), four links with joint 3 passive (three controls).
  for (const char* name : {"case_a", "three_link_passive_middle", "four_link_passive_third"}) {
    SCOPED_TRACE(name);
    const CollocationCase c = CollocationCaseOf(LoadCase(testing::CasePath(name)));
    CollocationSpec spec;
    spec.intervals = 4;
    spec.objective = CollocationObjective::kTime;
    spec.tf_s = 1.4;
    spec.umax_nm = 10;
    const HermiteSimpson t = Transcribe(c, spec);
    EXPECT_EQ(t.states(), 2 * c.chain.links);
    EXPECT_EQ(t.controls(), static_cast<int>(c.chain.active().size()));
    ExpectJacobianMatchesDifferences(t, PerturbedGuess(c, t, 1.4, 0.1));
  }
}

// objective_factor * grad f + J^T lambda, differenced, against the assembled Hessian (effort
// objective: its quadratic part is added to the same blocks).
void ExpectHessianMatchesDifferences(const HermiteSimpson& t, const std::vector<double>& z) {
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
      ASSERT_NEAR(dense[static_cast<size_t>(i) * nv + j], fd, 1e-5 * (1 + std::abs(fd))) << i << ", " << j;
    }
  }
}

TEST(Collocation, LagrangianHessianMatchesDifferencesOfTheGradient) {
  for (const char* name : {"case_a", "three_link_passive_middle"}) {
    SCOPED_TRACE(name);
    const CollocationCase c = CollocationCaseOf(LoadCase(testing::CasePath(name)));
    CollocationSpec spec;
    spec.intervals = name == std::string("case_a") ? 5 : 3;
    spec.objective = CollocationObjective::kEffort;
    spec.tf_s = 1.3;
    const HermiteSimpson t = Transcribe(c, spec);
    std::vector<double> z = ChainStraightLineGuess(c.chain, t, 1.3);
    for (size_t j = 0; j < z.size(); ++j) z[j] += 0.2 * std::cos(2.3 * j);
    ExpectHessianMatchesDifferences(t, z);
    // The regularised time objective: the effort couples tf with every torque.
    spec.objective = CollocationObjective::kTime;
    spec.umax_nm = 3.0;
    spec.effort_weight = 0.7;
    const HermiteSimpson timed = Transcribe(c, spec);
    std::vector<double> zt = ChainStraightLineGuess(c.chain, timed, 1.3);
    for (size_t j = 0; j < zt.size(); ++j) zt[j] += 0.2 * std::cos(2.3 * j);
    ExpectHessianMatchesDifferences(timed, zt);
  }
}

TEST(Collocation, ObjectiveGradientMatchesCentralDifferences) {
  const HermiteSimpson one = DoubleIntegratorTranscription(5, 1.7, CollocationObjective::kEffort);
  CollocationSpec spec;
  spec.intervals = 4;
  spec.objective = CollocationObjective::kEffort;
  spec.tf_s = 1.7;
  const HermiteSimpson three =
      Transcribe(CollocationCaseOf(LoadCase(testing::CasePath("four_link_passive_third"))), spec);
  spec.objective = CollocationObjective::kTime;
  spec.umax_nm = 2.0;
  spec.effort_weight = 0.3;
  const HermiteSimpson timed =
      Transcribe(CollocationCaseOf(LoadCase(testing::CasePath("four_link_passive_third"))), spec);
  for (const HermiteSimpson* t : {&one, &three, &timed}) {
    std::vector<double> z(t->num_variables());
    for (size_t j = 0; j < z.size(); ++j) z[j] = std::cos(1.3 * j);
    std::vector<double> g(z.size());
    t->ObjectiveGradient(z.data(), g.data());
    for (size_t j = 0; j < z.size(); ++j) {
      std::vector<double> zp = z, zm = z;
      zp[j] += 1e-6;
      zm[j] -= 1e-6;
      EXPECT_NEAR(g[j], (t->Objective(zp.data()) - t->Objective(zm.data())) / 2e-6, 1e-8) << j;
    }
  }
}

TEST(Collocation, TimeRegularisationAddsTheWeightedNormalisedEffortAndOnlyToTime) {
  HermiteSimpson plain = DoubleIntegratorTranscription(6, 1.5, CollocationObjective::kTime, 2.0);
  CollocationSpec spec = plain.spec();
  spec.effort_weight = 0.25;
  const HermiteSimpson regularised(MakeDynamics(2, 1, DoubleIntegrator{}), spec);
  std::vector<double> z = LinearGuess(regularised, 1.5);
  for (int k = 0; k <= 6; ++k) z[regularised.torque_index(k)] = 0.3 * k - 0.5;
  EXPECT_NEAR(regularised.Objective(z.data()), 1.5 + 0.25 * regularised.Effort(z.data()) / 4.0, 1e-15);
  EXPECT_EQ(plain.Objective(z.data()), 1.5);
  spec.objective = CollocationObjective::kEffort;
  EXPECT_THROW(HermiteSimpson(MakeDynamics(2, 1, DoubleIntegrator{}), spec), std::invalid_argument);
  spec.objective = CollocationObjective::kTime;
  spec.effort_weight = -1;
  EXPECT_THROW(HermiteSimpson(MakeDynamics(2, 1, DoubleIntegrator{}), spec), std::invalid_argument);
}

TEST(Collocation, NodeMeasuresCountChatteringNotSwitches) {
  const HermiteSimpson t = DoubleIntegratorTranscription(4, 1.0, CollocationObjective::kEffort);
  std::vector<double> z(t.num_variables(), 0.0);
  // Nodes u_0, u_1/2, ..., u_4: a bang-bang switch, then a zigzag of knots against midpoints.
  const double nodes[9] = {-1, -1, -1, 1, 1, 0.5, 1, 0.5, 1};
  for (int k = 0; k <= 4; ++k) {
    z[t.torque_index(k)] = nodes[2 * k];
    if (k < 4) z[t.midpoint_torque_index(k)] = nodes[2 * k + 1];
  }
  EXPECT_EQ(t.NodeSignChanges(z.data()), 1);
  EXPECT_DOUBLE_EQ(t.NodeVariation(z.data()), 2 + 4 * 0.5);
  EXPECT_EQ(t.NodeReversals(z.data(), 0, 0.1), 3);  // the zigzag's turns at u_2, u_5/2 and u_3
  EXPECT_EQ(t.NodeReversals(z.data(), 0, 0.6), 0);  // steps of 0.5 are below that
}

TEST(Collocation, PolishVerifiesACoarseChainSolutionAndLeavesTheTargetAlone) {
  // Three links, joint 2 passive, 40 intervals: the converged transcription's interpolant misses
  // eps0 by orders of magnitude (ft near 4e-3); the polish corrects its torque nodes until the
  // reference meets it. (At 30 intervals, ft 0.04, the Gauss-Newton step finds no descent.)
  const CollocationCase c = CollocationCaseOf(LoadCase(testing::CasePath("three_link_passive_middle")));
  CollocationSpec spec;
  spec.intervals = 40;
  spec.objective = CollocationObjective::kEffort;
  spec.tf_s = 2.868;
  const HermiteSimpson t = Transcribe(c, spec);
  CollocationSolverOptions solver;
  const CollocationSolution sol = SolveCollocation(t, ChainStraightLineGuess(c.chain, t, spec.tf_s), solver);
  ASSERT_TRUE(sol.converged) << sol.status;
  const CollocationCheck before = VerifyChainCollocation(c.chain, t, sol.z, c.beta, 0.0, ReferenceOptions{});
  ASSERT_GT(before.report.ft, 1e-8);
  CollocationPolishOptions options;
  options.target_ft = 1e-13;
  const CollocationPolish p = PolishChainCollocation(c.chain, t, sol.z, c.beta, options);
  EXPECT_EQ(p.stopped, "target");
  EXPECT_GE(p.steps, 1);
  EXPECT_DOUBLE_EQ(p.ft_before, before.report.ft);
  EXPECT_LE(p.ft_after, 1e-13);
  EXPECT_EQ(p.tf_change_s, 0.0);  // tf is fixed for effort
  const CollocationCheck after = VerifyChainCollocation(c.chain, t, p.z, c.beta, 0.0, ReferenceOptions{});
  EXPECT_LE(after.report.ft, 1e-12);
  EXPECT_LE(after.report.ft_check, 1e-12);
  // Only torque nodes moved, and not far.
  for (int k = 0; k <= t.intervals(); ++k)
    for (int i = 0; i < t.states(); ++i) EXPECT_EQ(p.z[t.state_index(k) + i], sol.z[t.state_index(k) + i]);
  EXPECT_GT(p.max_change_nm, 0.0);
  EXPECT_LT(p.max_change_nm, 0.1 * t.PeakTorque(sol.z.data()));
  options.target_ft = 0;
  EXPECT_THROW(PolishChainCollocation(c.chain, t, sol.z, c.beta, options), std::invalid_argument);
}

TEST(Collocation, EffortSumsEveryControlsExactIntegral) {
  // Controls u_j(t) = j + 1 + t (linear, held exactly by the quadratic interpolant): the effort is
  // sum_j integral (j + 1 + t)^2 dt over [0, T].
  const CollocationCase c = CollocationCaseOf(LoadCase(testing::CasePath("four_link_passive_third")));
  CollocationSpec spec;
  spec.intervals = 7;
  spec.tf_s = 1.9;
  const HermiteSimpson t = Transcribe(c, spec);
  ASSERT_EQ(t.controls(), 3);
  const std::vector<double> z = t.Pack([](double, double* x) { std::fill(x, x + 8, 0.0); },
                                       std::function<void(double, double*)>([](double time, double* u) {
                                         for (int j = 0; j < 3; ++j) u[j] = j + 1 + time;
                                       }),
                                       1.9);
  double exact = 0;
  for (int j = 0; j < 3; ++j) exact += (std::pow(j + 1 + 1.9, 3) - std::pow(j + 1, 3)) / 3;
  EXPECT_NEAR(t.Effort(z.data()), exact, 1e-12 * exact);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(t.Torque(z.data(), 0.77, j), j + 1.77, 1e-13);
}

TEST(Collocation, ChainDynamicsAreChainModelsWithZeroTorqueAtPassiveJoints) {
  // Three links, joint 2 passive: the controls (u1, u3) enter as tau = (u1, 0, u3), and nothing
  // else drives joint 2.
  const ChainParams chain = LoadCase(testing::CasePath("three_link_passive_middle")).model;
  const Dynamics d = ChainDynamics(chain);
  ASSERT_EQ(d.states, 6);
  ASSERT_EQ(d.controls, 2);
  const ChainModel<3> model(chain);
  const double x[6] = {0.3, -0.7, 1.1, 0.4, -1.3, 0.9}, u[2] = {2.5, -1.5};
  double dx[6];
  d.f(x, u, dx);
  ChainState<double, 3> s;
  for (int j = 0; j < 3; ++j) s.q[j] = x[j], s.dq[j] = x[3 + j];
  const auto ddq = model.Accelerations(s, {2.5, 0.0, -1.5});
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(dx[j], x[3 + j]);
    EXPECT_NEAR(dx[3 + j], ddq[j], 1e-13 * (1 + std::abs(ddq[j])));
  }
  // A torque at joint 2 would change the accelerations: the comparison above can fail.
  const auto driven = model.Accelerations(s, {2.5, 1.0, -1.5});
  EXPECT_GT(std::abs(driven[1] - ddq[1]), 1e-3);
  // The Jet path gives the same values.
  IntervalJet xj[6], uj[2], dxj[6];
  for (int i = 0; i < 6; ++i) xj[i] = IntervalJet(x[i], i);
  for (int i = 0; i < 2; ++i) uj[i] = IntervalJet(u[i], 6 + i);
  d.f_jet(xj, uj, dxj);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(dxj[i].a, dx[i], 1e-14 * (1 + std::abs(dx[i])));
}

TEST(Collocation, TwoLinkChainDynamicsEqualThePendubotClosedForm) {
  const Case c = LoadCase(testing::CasePath("case_a"));
  const Dynamics chain = ChainDynamics(c.model);
  const Dynamics closed = PendubotDynamics(PendubotModel(LumpedFromChain(c.model)));
  ASSERT_EQ(chain.controls, 1);
  for (int k = 0; k < 20; ++k) {
    const double x[4] = {std::sin(1.1 * k), 2 * std::cos(0.7 * k), 3 * std::sin(0.3 * k + 1), -std::cos(1.9 * k)};
    const double u = 4 * std::sin(2.3 * k);
    double a[4], b[4];
    chain.f(x, &u, a);
    closed.f(x, &u, b);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(a[i], b[i], 1e-12 * (1 + std::abs(b[i]))) << k << ", " << i;
  }
}

// Smooth torques for the three active joints of four_link_passive_third (one period 2 pi / w).
JointHarmonics<double> SomeTorques(int joints, double w) {
  JointHarmonics<double> h;
  h.joints = joints;
  for (int s = 0; s < joints; ++s) {
    h.joint[s].d = 2;
    h.joint[s].w = w;
    h.joint[s].a[0] = 1.5 - 0.7 * s;
    h.joint[s].a[1] = 0.6 + 0.2 * s;
    h.joint[s].phi[0] = 0.3 * s;
    h.joint[s].phi[1] = 1.0 + 0.5 * s;
  }
  return h;
}

TEST(Collocation, ChainTorqueReferenceMatchesTheFourierReference) {
  // The same torques as functions with breaks (SimulateChainReferenceTorque) and as series
  // (SimulateChainReference): one terminal state, and zero torque at the passive joint.
  const Case c = LoadCase(testing::CasePath("four_link_passive_third"));
  const CollocationCase cc = CollocationCaseOf(c);
  const JointHarmonics<double> h = SomeTorques(3, 3.0);
  const double tf_s = 2 * M_PI / 3.0;
  std::vector<std::function<double(double)>> torques;
  for (int s = 0; s < 3; ++s) torques.push_back([&h, s](double t) { return FourierTorque(h.joint[s], t); });
  const std::vector<double> breaks{0.3, 0.9, 1.5};
  const ChainReferenceRun a =
      SimulateChainReferenceTorque(cc.chain, torques, tf_s, breaks, cc.start, 3.0, 0.05, ReferenceOptions{});
  const ChainReferenceRun b = SimulateChainReference(cc.chain, h, cc.start, 3.0, 0.05, ReferenceOptions{});
  ASSERT_TRUE(a.ok) << a.message;
  ASSERT_TRUE(b.ok) << b.message;
  ASSERT_EQ(a.at_tf.size(), 8u);
  double moved = 0;
  for (int i = 0; i < 8; ++i) {
    EXPECT_NEAR(a.at_tf[i], b.at_tf[i], 1e-9) << i;
    EXPECT_NEAR(a.at_end[i], b.at_end[i], 1e-9) << i;
    moved = std::max(moved, std::abs(a.at_tf[i] - cc.start[i]));
  }
  EXPECT_GT(moved, 0.1);  // the torques did something
  ASSERT_FALSE(a.samples.empty());
  for (const Sample& s : a.samples) {
    EXPECT_EQ(s.tau[2], 0.0) << s.t;  // joint 3 passive
    if (s.t >= tf_s) {
      EXPECT_EQ(s.tau[0], 0.0) << s.t;  // cut at tf
    }
    if (s.t < tf_s) {
      EXPECT_EQ(s.tau[0], FourierTorque(h.joint[0], s.t));  // joint 1 is the first series
    }
  }
  // A torque count that does not match the active joints is a failed run, not a guess.
  torques.pop_back();
  EXPECT_FALSE(SimulateChainReferenceTorque(cc.chain, torques, tf_s, breaks, cc.start, 0, 0, ReferenceOptions{}).ok);
}

TEST(Collocation, ChainDefectsOfTheReferenceTrajectoryShrinkAtFifthOrder) {
  // Smooth torques on four links integrated by CVODES, sampled at the knots: the local defects are
  // O(h^5), so halving h divides the largest by about 32 (16 intervals are still too coarse for
  // that).
  const CollocationCase c = CollocationCaseOf(LoadCase(testing::CasePath("four_link_passive_third")));
  const JointHarmonics<double> h = SomeTorques(3, 3.0);
  const double tf_s = 2 * M_PI / 3.0;
  double previous = 0;
  for (int intervals : {32, 64, 128}) {
    CollocationSpec spec;
    spec.intervals = intervals;
    spec.objective = CollocationObjective::kFeasible;
    spec.tf_s = tf_s;
    const HermiteSimpson t = Transcribe(c, spec);
    const std::vector<double> z = ChainFourierGuess(c.chain, t, h, tf_s);
    std::vector<double> d(t.num_constraints());
    ASSERT_TRUE(t.Defects(z.data(), d.data()));
    const double worst = MaxAbs(d);
    if (previous > 0) {
      EXPECT_GT(previous / worst, 20.0) << intervals << ": " << previous << " -> " << worst;
    }
    previous = worst;
  }
  EXPECT_LT(previous, 1e-5);
  // A trajectory that is not the torques' (the wrong torque sign) does not satisfy the defects.
  CollocationSpec spec;
  spec.intervals = 128;
  spec.objective = CollocationObjective::kFeasible;
  spec.tf_s = tf_s;
  const HermiteSimpson t = Transcribe(c, spec);
  std::vector<double> z = ChainFourierGuess(c.chain, t, h, tf_s);
  for (int k = 0; k <= 128; ++k) z[t.torque_index(k, 1)] *= -1;
  std::vector<double> d(t.num_constraints());
  ASSERT_TRUE(t.Defects(z.data(), d.data()));
  EXPECT_GT(MaxAbs(d), 1e-5);
}

// The straight line solved on 25 intervals (its objective into *coarse_objective), its
// interpolants the start on `intervals`.
CollocationSolution SolveFromStraightLine(const CollocationCase& c, CollocationSpec spec, int intervals,
                                          HermiteSimpson* out, double* coarse_objective) {
  spec.intervals = 25;
  const HermiteSimpson coarse = Transcribe(c, spec);
  const CollocationSolution first =
      SolveCollocation(coarse, ChainStraightLineGuess(c.chain, coarse, spec.tf_s), CollocationSolverOptions{});
  EXPECT_TRUE(first.converged) << first.status;
  spec.intervals = intervals;
  *out = Transcribe(c, spec);
  const HermiteSimpson& t = *out;
  const double end = std::nextafter(spec.tf_s, 0.0);
  const std::vector<double> guess = t.Pack([&](double time, double* x) { coarse.StateAt(first.z.data(), time, x); },
                                           std::function<void(double, double*)>([&](double time, double* u) {
                                             for (int j = 0; j < t.controls(); ++j)
                                               u[j] = coarse.Torque(first.z.data(), std::min(time, end), j);
                                           }),
                                           spec.tf_s);
  *coarse_objective = first.objective;
  return SolveCollocation(t, guess, CollocationSolverOptions{});
}

TEST(Collocation, CaseAMinimumEffortIsVerifiedByTheReferenceAtEps0) {
  // At 40 intervals the scheme's own error still leaves ft near 1e-9; at 100 it verifies.
  const Case c = LoadCase(testing::CasePath("case_a"));
  const CollocationCase cc = CollocationCaseOf(c);
  CollocationSpec spec;
  spec.objective = CollocationObjective::kEffort;
  spec.tf_s = 1.3749;
  HermiteSimpson t = Transcribe(cc, spec);
  double coarse = 0;
  const CollocationSolution s = SolveFromStraightLine(cc, spec, 100, &t, &coarse);
  ASSERT_TRUE(s.converged) << s.status;
  EXPECT_NEAR(s.objective / coarse, 1.0, 1e-3);  // the mesh barely moves the optimum
  const CollocationCheck check = VerifyChainCollocation(cc.chain, t, s.z, cc.beta, 0.0, ReferenceOptions{});
  ASSERT_TRUE(check.report.ok) << check.report.message;
  EXPECT_LE(check.report.ft, c.eps0);
  EXPECT_LE(check.report.ft_check, c.eps0);
  EXPECT_NEAR(check.report.tf_s, 1.3749, 1e-15);
  EXPECT_NEAR(check.report.effort, s.objective, 1e-12 * s.objective);
  // Below the printed Fourier torque (eq. 24, tf = 2 pi / 4.57 = 1.3749 s; it misses the target
  // slightly): (pi / w) sum A_i^2, about 35 N^2 m^2 s.
  const Harmonics<double> h = c.layout.Expand(testing::PaperThetaCaseA().data());
  double fourier = 0;
  for (int i = 0; i < h.d; ++i) fourier += M_PI / h.w * h.a[i] * h.a[i];
  EXPECT_LT(s.objective, fourier);

  // The Pendubot's closed-form dynamics (the transcription before chains) reach the same optimum
  // from the same start: the chain path changes rounding, not the problem.
  CollocationSpec closed_spec = t.spec();
  const HermiteSimpson closed(PendubotDynamics(PendubotModel(LumpedFromChain(c.model))), closed_spec);
  const CollocationSolution s2 = SolveCollocation(closed, s.z, CollocationSolverOptions{});
  ASSERT_TRUE(s2.converged) << s2.status;
  EXPECT_NEAR(s2.objective / s.objective, 1.0, 1e-9);
  double dz = 0;
  for (size_t j = 0; j < s.z.size(); ++j) dz = std::max(dz, std::abs(s.z[j] - s2.z[j]));
  EXPECT_LT(dz, 1e-6);
}

TEST(Collocation, ThreeLinkMinimumEffortIsVerifiedByTheReferenceAtEps0) {
  // Joint 2 passive, rest to rest in the tf of the committed Fourier solution: the free optimum
  // is verified by both reference settings, lies below that solution's effort, and never drives
  // the passive joint. The scheme's error decides the mesh: at 100 intervals ft is about 5e-6, at
  // 400 about 9e-11 (O(h^8) in ft), so 600.
  const Case c = LoadCase(testing::CasePath("three_link_passive_middle"));
  const CollocationCase cc = CollocationCaseOf(c);
  CollocationSpec spec;
  spec.objective = CollocationObjective::kEffort;
  spec.tf_s = 2.868;
  HermiteSimpson t = Transcribe(cc, spec);
  double coarse = 0;  // 25 intervals are too few for three links: not compared
  const CollocationSolution s = SolveFromStraightLine(cc, spec, 600, &t, &coarse);
  ASSERT_TRUE(s.converged) << s.status;
  EXPECT_LT(s.max_defect, 1e-9);
  const CollocationCheck check = VerifyChainCollocation(cc.chain, t, s.z, cc.beta, 0.01, ReferenceOptions{});
  ASSERT_TRUE(check.report.ok) << check.report.message;
  EXPECT_LE(check.report.ft, c.eps0);
  EXPECT_LE(check.report.ft_check, c.eps0);
  ASSERT_EQ(check.report.err_q.size(), 3u);
  for (int j = 0; j < 3; ++j) EXPECT_LT(std::abs(check.report.err_q[j]), 1e-4) << j;

  const std::vector<double> theta = ReadSolutionTheta(
      std::string(PENDUBENCH_SOURCE_DIR) + "/results/nlink/solutions/three_link_passive_middle.toml", c.layout);
  const JointHarmonics<double> h = c.layout.ExpandJoints(theta.data());
  double fourier = 0;  // (pi / w) sum over joints and harmonics of A^2
  for (int s2 = 0; s2 < h.joints; ++s2)
    for (int i = 0; i < h.joint[s2].d; ++i) fourier += M_PI / h.joint[s2].w * h.joint[s2].a[i] * h.joint[s2].a[i];
  EXPECT_NEAR(2 * M_PI / h.joint[0].w, 2.868, 1e-3);
  EXPECT_LT(s.objective, fourier);

  double driven = 0;
  for (const Sample& p : check.samples) {
    EXPECT_EQ(p.tau[1], 0.0) << p.t;
    driven = std::max({driven, std::abs(p.tau[0]), std::abs(p.tau[2])});
    const std::vector<double> tau = JointTorques(cc.chain, t, s.z.data(), p.t);
    EXPECT_EQ(tau[1], 0.0);
    EXPECT_EQ(tau[0], p.tau[0]);
    EXPECT_EQ(tau[2], p.tau[2]);
  }
  EXPECT_GT(driven, 0.1);
}

}  // namespace
}  // namespace pendubench
