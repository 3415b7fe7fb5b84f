// The CVODES reference integrator checked against physics it must respect: conservation without
// torque, the work-energy and momentum balances (eq. 11), the passive-joint constraint (eq. 7), and
// the disturbance observer's error dynamics (eqs. 20-22).
#include "core/reference.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace pendubench {
namespace {

// Every reference method: each must pass the same physics.
constexpr ReferenceMethod kEveryMethod[] = {ReferenceMethod::kBdf, ReferenceMethod::kAdams,
                                            ReferenceMethod::kRungeKutta78};

// A two-link sample's state as the closed-form model takes it.
State<double> X(const Sample& s) { return {s.q[0], s.q[1], s.dq[0], s.dq[1]}; }

// Case A: uniform rods with I about the joint, a = (1.333, 0.333, 0.5) (see PAPER-NOTES.md).
PendubotModel CaseAModel() {
  ModelParams p;
  p.a1 = 1.333;
  p.a2 = 0.333;
  p.a3 = 0.5;
  p.l1 = 1.0;
  p.l2 = 1.0;
  return PendubotModel(p);
}

// The paper's printed solution (24): (w, A1..A4, phi1..phi4).
Harmonics<double> PaperHarmonics() {
  Harmonics<double> h;
  h.d = 4;
  h.w = 4.57;
  const double a[4] = {3.81, 4.65, 3.84, 0.0};
  const double phi[4] = {0.0, 4.16, 2.41, 5.71};
  for (int i = 0; i < 4; ++i) {
    h.a[i] = a[i];
    h.phi[i] = phi[i];
  }
  return h;
}

double Tf(const Harmonics<double>& h) { return 2.0 * M_PI / h.w; }

// u(t) without the cut at tf: gives the left limit at tf for quadratures over [0, tf].
double HarmonicSum(const Harmonics<double>& h, double t) {
  double u = 0.0;
  for (int i = 0; i < h.d; ++i) u += h.a[i] * std::sin(double(i + 1) * h.w * t + h.phi[i]);
  return u;
}

// Cumulative composite Simpson on a uniform grid: out[j] = integral from t_0 to t_{2j}.
std::vector<double> CumulativeSimpson(const std::vector<double>& f, double dt) {
  std::vector<double> out{0.0};
  for (std::size_t k = 0; k + 2 < f.size(); k += 2) {
    out.push_back(out.back() + dt / 3.0 * (f[k] + 4.0 * f[k + 1] + f[k + 2]));
  }
  return out;
}

const State<double> kRest{0.0, 0.0, 0.0, 0.0};

void ExpectOrderedSamples(const ReferenceRun& run, double tf, double t_end) {
  ASSERT_FALSE(run.samples.empty());
  EXPECT_EQ(run.samples.front().t, 0.0);
  EXPECT_EQ(run.samples.back().t, t_end);
  for (std::size_t k = 1; k < run.samples.size(); ++k) {
    ASSERT_GT(run.samples[k].t - run.samples[k - 1].t, 1e-12) << "k = " << k;
  }
  const auto at_tf = std::find_if(run.samples.begin(), run.samples.end(), [&](const Sample& s) { return s.t == tf; });
  ASSERT_NE(at_tf, run.samples.end());
  EXPECT_EQ(at_tf->q[0], run.at_tf.q1);
  EXPECT_EQ(at_tf->dq[1], run.at_tf.dq2);
  EXPECT_EQ(run.samples.back().q[1], run.at_end.q2);
}

// 1. No torque: E (eq. 5) and L (eq. 11) are first integrals of the free arm. BDF's global error
// over 10 s is about 100 rtol: 1e-10 needs rtol = 1e-13; the defaults (1e-12) hold 5e-10.
struct Drift {
  double energy = 0, momentum = 0;  // max relative deviation over the samples
};
Drift FreeMotionDrift(const ReferenceOptions& options) {
  const PendubotModel model = CaseAModel();
  Harmonics<double> h = PaperHarmonics();
  for (int i = 0; i < h.d; ++i) h.a[i] = 0.0;
  const State<double> x0{0.3, -0.5, 1.2, -2.0};
  const ReferenceRun run = SimulateReference(model, h, x0, 10.0, 0.01, options);
  EXPECT_TRUE(run.ok) << run.message;
  ExpectOrderedSamples(run, Tf(h), 10.0);
  const double e0 = model.KineticEnergy(x0), l0 = model.AngularMomentum(x0);
  EXPECT_GT(e0, 0.1);
  EXPECT_GT(std::abs(l0), 0.1);
  Drift drift;
  double q2_lo = x0.q2, q2_hi = x0.q2;
  for (const Sample& s : run.samples) {
    EXPECT_EQ(s.tau[0], 0.0);
    drift.energy = std::max(drift.energy, std::abs(model.KineticEnergy(X(s)) - e0) / e0);
    drift.momentum = std::max(drift.momentum, std::abs(model.AngularMomentum(X(s)) - l0) / std::abs(l0));
    q2_lo = std::min(q2_lo, s.q[1]);
    q2_hi = std::max(q2_hi, s.q[1]);
  }
  // The elbow really swings, so the check is not satisfied by a trivial motion.
  EXPECT_GT(q2_hi - q2_lo, 0.5);
  return drift;
}

TEST(Reference, FreeMotionConservesEnergyAndMomentum) {
  for (ReferenceMethod method : kEveryMethod) {
    SCOPED_TRACE(ToString(method));
    ReferenceOptions tight;
    tight.method = method;
    tight.rtol = 1e-13;
    tight.atol = 1e-15;
    const Drift strict = FreeMotionDrift(tight);
    EXPECT_LT(strict.energy, 1e-10);
    EXPECT_LT(strict.momentum, 1e-10);
    ReferenceOptions defaults;
    defaults.method = method;
    const Drift at_defaults = FreeMotionDrift(defaults);
    EXPECT_LT(at_defaults.energy, 5e-10);
    EXPECT_LT(at_defaults.momentum, 5e-10);
  }
}

// The paper's solution from rest on a uniform grid with tf on it: dt = tf / 20000.
struct FineRun {
  static constexpr int kIntervals = 20000;
  PendubotModel model = CaseAModel();
  Harmonics<double> h = PaperHarmonics();
  double tf = Tf(h);
  double dt = tf / kIntervals;
  ReferenceRun run = SimulateReference(model, h, kRest, 0.0, dt, ReferenceOptions{});
};

const FineRun& Fine() {
  static const FineRun fine;
  return fine;
}

TEST(Reference, SamplesLandOnTheGridAndOnTfOnce) {
  const FineRun& f = Fine();
  ASSERT_TRUE(f.run.ok) << f.run.message;
  // k dt lands on tf up to rounding: one sample there, not two.
  ASSERT_EQ(f.run.samples.size(), std::size_t(FineRun::kIntervals + 1));
  ExpectOrderedSamples(f.run, f.tf, f.tf);
  for (std::size_t k = 0; k < f.run.samples.size(); ++k) {
    const Sample& s = f.run.samples[k];
    ASSERT_NEAR(s.t, double(k) * f.dt, 1e-12);
    // The recorded torque is u(t) of eq. 9, zero exactly at tf; no observer, no disturbance.
    ASSERT_EQ(s.tau[0], FourierTorque(f.h, s.t));
    ASSERT_EQ(s.d1, 0.0);
    ASSERT_EQ(s.d_hat1, 0.0);
  }
  EXPECT_EQ(f.run.samples.back().tau[0], 0.0);
  EXPECT_EQ(f.run.at_end.q1, f.run.at_tf.q1);
}

// 2. Work-energy: the integral of tau1 q1' over [0, t] equals E(t) - E(0), and E(0) = 0.
TEST(Reference, WorkEqualsEnergyChange) {
  const FineRun& f = Fine();
  ASSERT_TRUE(f.run.ok) << f.run.message;
  std::vector<double> power;
  for (const Sample& s : f.run.samples) power.push_back(HarmonicSum(f.h, s.t) * s.dq[0]);
  const std::vector<double> work = CumulativeSimpson(power, f.dt);
  ASSERT_EQ(work.size(), std::size_t(FineRun::kIntervals / 2 + 1));
  double peak_work_j = 0, max_err_j = 0;
  for (std::size_t j = 0; j < work.size(); ++j) {
    peak_work_j = std::max(peak_work_j, std::abs(work[j]));
    max_err_j = std::max(max_err_j, std::abs(work[j] - f.model.KineticEnergy(X(f.run.samples[2 * j]))));
  }
  ASSERT_GT(peak_work_j, 1.0);
  EXPECT_LT(max_err_j, 1e-9 * peak_work_j);
}

// 3. Momentum balance (eq. 11): the integral of u over [0, t] equals L(t) - L(0). Over the full
// period the harmonics integrate to zero, so L(tf) = 0 from rest.
TEST(Reference, TorqueImpulseEqualsMomentumChange) {
  const FineRun& f = Fine();
  ASSERT_TRUE(f.run.ok) << f.run.message;
  std::vector<double> u;
  for (const Sample& s : f.run.samples) u.push_back(HarmonicSum(f.h, s.t));
  const std::vector<double> impulse = CumulativeSimpson(u, f.dt);
  double peak = 0, max_err = 0;
  for (std::size_t j = 0; j < impulse.size(); ++j) {
    peak = std::max(peak, std::abs(impulse[j]));
    max_err = std::max(max_err, std::abs(impulse[j] - f.model.AngularMomentum(X(f.run.samples[2 * j]))));
  }
  ASSERT_GT(peak, 0.5);
  EXPECT_LT(max_err, 1e-9 * peak);
  EXPECT_LT(std::abs(impulse.back()), 1e-12);
  EXPECT_LT(std::abs(f.model.AngularMomentum(f.run.at_tf)), 1e-9);
}

// 4. The passive-joint constraint (eq. 7), M12 q1'' + M22 q2'' + H2 = 0, and joint 1's equation
// M11 q1'' + M12 q2'' + H1 = tau1, with q'' from central differences of the sampled velocities
// (independent of the model's Derivative) and from Derivative itself.
TEST(Reference, TrajectorySatisfiesPassiveJointConstraint) {
  const FineRun& f = Fine();
  ASSERT_TRUE(f.run.ok) << f.run.message;
  const auto& s = f.run.samples;
  double max_model = 0, max_fd_passive = 0, max_fd_active = 0, peak_tau = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const State<double> dx = f.model.Derivative(X(s[k]), s[k].tau[0]);
    max_model = std::max(max_model, std::abs(f.model.PassiveJointResidual(X(s[k]), dx.dq1, dx.dq2)));
    if (k == 0 || k + 1 >= s.size()) continue;  // the torque jumps at tf, the last sample
    const double ddq1 = (s[k + 1].dq[0] - s[k - 1].dq[0]) / (2.0 * f.dt);
    const double ddq2 = (s[k + 1].dq[1] - s[k - 1].dq[1]) / (2.0 * f.dt);
    max_fd_passive = std::max(max_fd_passive, std::abs(f.model.PassiveJointResidual(X(s[k]), ddq1, ddq2)));
    const auto m = f.model.Inertia(s[k].q[1]);
    const auto hc = f.model.Coriolis(X(s[k]));
    max_fd_active = std::max(max_fd_active, std::abs(m[0] * ddq1 + m[1] * ddq2 + hc[0] - s[k].tau[0]));
    peak_tau = std::max(peak_tau, std::abs(s[k].tau[0]));
  }
  EXPECT_LT(max_model, 1e-12);
  EXPECT_LT(max_fd_passive, 1e-5);
  EXPECT_LT(max_fd_active, 1e-5);
  EXPECT_GT(peak_tau, 5.0);
}

Disturbance Constant(double value) {
  Disturbance d;
  DisturbanceTerm t;
  t.kind = DisturbanceTerm::Kind::kConstant;
  t.value = value;
  d.terms.push_back(t);
  return d;
}

// Case C's assumed disturbance: d1 = 0.2 + 0.1 sin(2 t) from t = 0.
Disturbance CaseC() {
  Disturbance d = Constant(0.2);
  DisturbanceTerm s;
  s.kind = DisturbanceTerm::Kind::kSinusoid;
  s.amplitude = 0.1;
  s.omega_rad_s = 2.0;
  d.terms.push_back(s);
  return d;
}

// d/dt d_hat = G (d - d_hat), G = c [[1, 0], [1, 1]] M^-1: the observer's error dynamics.
std::array<double, 2> ObserverRate(const PendubotModel& model, double c, const Sample& s) {
  const auto m = model.Inertia(s.q[1]);
  const double e1 = s.d1 - s.d_hat1, e2 = -s.d_hat2;
  const double inv_det = 1.0 / (m[0] * m[2] - m[1] * m[1]);
  const double s1 = (m[2] * e1 - m[1] * e2) * inv_det, s2 = (m[0] * e2 - m[1] * e1) * inv_det;
  return {c * s1, c * (s1 + s2)};
}

// 5a. The estimate evolves by d/dt d_hat = G (d - d_hat), checked by central differences on a grid
// fine enough for the observer's fast mode (about 11 c at q2 = 0).
TEST(Reference, ObserverFollowsItsErrorDynamics) {
  const PendubotModel model = CaseAModel();
  const Harmonics<double> h = PaperHarmonics();
  const double c = 20.0, dt = 2e-5;
  const ReferenceRun run = SimulateClosedLoop(model, h, kRest, CaseC(), c, 0.3, dt, ReferenceOptions{});
  ASSERT_TRUE(run.ok) << run.message;
  const auto& s = run.samples;
  EXPECT_EQ(s.front().d_hat1, 0.0);  // z(0) = -p(q'(0))
  EXPECT_EQ(s.front().d_hat2, 0.0);
  double max_rate_err = 0, peak_rate = 0;
  for (std::size_t k = 1; k + 1 < s.size(); ++k) {
    const double span = s[k + 1].t - s[k - 1].t;
    const double fd1 = (s[k + 1].d_hat1 - s[k - 1].d_hat1) / span;
    const double fd2 = (s[k + 1].d_hat2 - s[k - 1].d_hat2) / span;
    const auto rate = ObserverRate(model, c, s[k]);
    max_rate_err = std::max({max_rate_err, std::abs(fd1 - rate[0]), std::abs(fd2 - rate[1])});
    peak_rate = std::max({peak_rate, std::abs(rate[0]), std::abs(rate[1])});
  }
  EXPECT_GT(peak_rate, 5.0);
  EXPECT_LT(max_rate_err, 1e-4 * peak_rate);
}

// A constant d1 = 0.2: d_hat1 converges to it and d_hat2 to d2 = 0. d_hat2 is not zero on the way:
// row 2 of [[1, 0], [1, 1]] M^-1 is (-a3 cos q2, a1 + a3 cos q2) / det M, so the joint-1 error drives
// it. Only d_hat1 enters the control (eq. 22).
TEST(Reference, ObserverConvergesToConstantDisturbance) {
  const PendubotModel model = CaseAModel();
  const Harmonics<double> h = PaperHarmonics();
  const double c = 20.0;
  const ReferenceRun run = SimulateClosedLoop(model, h, kRest, Constant(0.2), c, 3.0, 1e-3, ReferenceOptions{});
  ASSERT_TRUE(run.ok) << run.message;
  ExpectOrderedSamples(run, Tf(h), 3.0);
  double peak_d_hat2 = 0;
  for (const Sample& x : run.samples) {
    EXPECT_EQ(x.d1, 0.2);
    peak_d_hat2 = std::max(peak_d_hat2, std::abs(x.d_hat2));
    if (x.t < 1.5) continue;  // the slow mode (about 0.5 c) has decayed by e^-15
    EXPECT_LT(std::abs(x.d_hat1 - 0.2), 1e-6) << "t = " << x.t;
    EXPECT_LT(std::abs(x.d_hat2), 1e-6) << "t = " << x.t;
  }
  EXPECT_GT(peak_d_hat2, 1e-3);  // the transient is real (see above)
  EXPECT_LT(peak_d_hat2, 0.2);
  EXPECT_LT(std::abs(run.samples.back().d_hat1 - 0.2), 1e-10);
  EXPECT_LT(std::abs(run.samples.back().d_hat2), 1e-10);
  // With the estimate converged, the controller cancels d1: tau1 = u - d_hat1, u = 0 after tf.
  EXPECT_NEAR(run.samples.back().tau[0], -0.2, 1e-10);
}

// The paper's reading (d2 = 0, so d_hat2 is held at zero): d_hat2 stays 0, d_hat1 still converges
// to d1, by another path than with both components (the joint-1 row of G no longer sees d_hat2).
TEST(Reference, ObserverWithDHat2HeldAtZeroConvergesToo) {
  const PendubotModel model = CaseAModel();
  const Harmonics<double> h = PaperHarmonics();
  const ReferenceRun both = SimulateClosedLoop(model, h, kRest, Constant(0.2), 20.0, 3.0, 1e-3, ReferenceOptions{});
  const ReferenceRun one =
      SimulateClosedLoop(model, h, kRest, Constant(0.2), 20.0, 3.0, 1e-3, ReferenceOptions{}, nullptr, false);
  ASSERT_TRUE(both.ok && one.ok) << one.message;
  ASSERT_EQ(one.samples.size(), both.samples.size());
  double apart = 0;
  for (size_t k = 0; k < one.samples.size(); ++k) {
    const Sample& x = one.samples[k];
    EXPECT_EQ(x.d_hat2, 0.0) << "t = " << x.t;
    apart = std::max(apart, std::abs(x.d_hat1 - both.samples[k].d_hat1));
    if (x.t >= 1.5) {
      EXPECT_LT(std::abs(x.d_hat1 - 0.2), 1e-6) << "t = " << x.t;
    }
  }
  EXPECT_GT(apart, 1e-4);  // the two observers differ on the way
  EXPECT_NEAR(one.samples.back().tau[0], -0.2, 1e-10);
}

// The same with the paper's gain rule: c = 2 a3 max|q2'| over the nominal run. The rule's gain is
// small (about 5.7), so give it 5 s.
TEST(Reference, ObserverWithRuleGainConverges) {
  const PendubotModel model = CaseAModel();
  const Harmonics<double> h = PaperHarmonics();
  const double horizon_s = 5.0;
  const double c = ObserverGainByRule(model, h, kRest, horizon_s, 2.0, ReferenceOptions{});
  const ReferenceRun nominal = SimulateReference(model, h, kRest, horizon_s, 1e-3, ReferenceOptions{});
  ASSERT_TRUE(nominal.ok) << nominal.message;
  EXPECT_DOUBLE_EQ(c, 2.0 * 0.5 * nominal.max_abs_dq2);
  ASSERT_GT(c, 1.0);
  const ReferenceRun run = SimulateClosedLoop(model, h, kRest, Constant(0.2), c, horizon_s, 1e-2, ReferenceOptions{});
  ASSERT_TRUE(run.ok) << run.message;
  EXPECT_LT(std::abs(run.samples.back().d_hat1 - 0.2), 1e-7);
  EXPECT_LT(std::abs(run.samples.back().d_hat2), 1e-7);
}

// 5b. Case C: with the observer the terminal angles stay nearer the undisturbed ones. What is left
// comes from the estimate's lag, whose impulse falls as 1/c; the rule's gain (about 5.7) only
// halves the error of the observer-off run on this trajectory, c = 100 cuts it more than tenfold.
TEST(Reference, ObserverRejectsCaseCDisturbance) {
  const PendubotModel model = CaseAModel();
  const Harmonics<double> h = PaperHarmonics();
  const double horizon_s = 3.0;
  const ReferenceOptions options;
  const ReferenceRun nominal = SimulateReference(model, h, kRest, horizon_s, 0.0, options);
  ASSERT_TRUE(nominal.ok) << nominal.message;
  auto angle_error = [&](double c) {
    const ReferenceRun run = SimulateClosedLoop(model, h, kRest, CaseC(), c, horizon_s, 0.0, options);
    EXPECT_TRUE(run.ok) << run.message;
    EXPECT_EQ(run.samples.size(), 2u);  // sample_dt <= 0: tf and the end only
    return std::hypot(run.at_end.q1 - nominal.at_end.q1, run.at_end.q2 - nominal.at_end.q2);
  };
  const double off = angle_error(0.0);
  const double rule = angle_error(ObserverGainByRule(model, h, kRest, horizon_s, 2.0, options));
  const double c100 = angle_error(100.0), c400 = angle_error(400.0);
  EXPECT_GT(off, 1.0);
  EXPECT_LT(1.5 * rule, off) << "rule " << rule << ", off " << off;
  EXPECT_LT(10.0 * c100, off) << "c = 100: " << c100 << ", off " << off;
  EXPECT_NEAR(c100 / c400, 4.0, 0.5);  // the 1/c law of the lag
}

// A step inside the horizon is a breakpoint: d1 switches exactly there and the observer follows.
TEST(Reference, StepDisturbanceIsABreakpoint) {
  const PendubotModel model = CaseAModel();
  const Harmonics<double> h = PaperHarmonics();
  Disturbance d;
  DisturbanceTerm step;
  step.kind = DisturbanceTerm::Kind::kStep;
  step.value = -0.3;
  step.start_s = 0.7;
  d.terms.push_back(step);
  const ReferenceRun run = SimulateClosedLoop(model, h, kRest, d, 20.0, 3.0, 0.05, ReferenceOptions{});
  ASSERT_TRUE(run.ok) << run.message;
  for (const Sample& s : run.samples) {
    EXPECT_EQ(s.d1, s.t >= 0.7 ? -0.3 : 0.0) << "t = " << s.t;
    if (s.t < 0.7) {
      EXPECT_LT(std::abs(s.d_hat1), 1e-9) << "t = " << s.t;
    }
  }
  EXPECT_LT(std::abs(run.samples.back().d_hat1 + 0.3), 1e-6);
}

// Observer off and no disturbance: exactly the open-loop reference.
TEST(Reference, ClosedLoopWithoutObserverOrDisturbanceIsOpenLoop) {
  const PendubotModel model = CaseAModel();
  const Harmonics<double> h = PaperHarmonics();
  const ReferenceRun open = SimulateReference(model, h, kRest, 2.0, 0.1, ReferenceOptions{});
  const ReferenceRun closed = SimulateClosedLoop(model, h, kRest, Disturbance{}, 0.0, 2.0, 0.1, ReferenceOptions{});
  ASSERT_TRUE(open.ok && closed.ok);
  ASSERT_EQ(open.samples.size(), closed.samples.size());
  EXPECT_EQ(open.at_end.q1, closed.at_end.q1);
  EXPECT_EQ(open.at_end.dq2, closed.at_end.dq2);
  EXPECT_EQ(open.max_abs_dq2, closed.max_abs_dq2);
}

// The check setting of verification: Adams-Moulton is an independent multistep family, so its
// terminal state agrees with BDF's to the tolerance's order, not bit for bit.
TEST(Reference, AdamsAndBdfAgreeToTheTolerance) {
  const PendubotModel m = CaseAModel();
  ReferenceOptions bdf, adams;
  adams.method = ReferenceMethod::kAdams;
  const ReferenceRun a = SimulateReference(m, PaperHarmonics(), State<double>{}, 0, 0, bdf);
  const ReferenceRun b = SimulateReference(m, PaperHarmonics(), State<double>{}, 0, 0, adams);
  ASSERT_TRUE(a.ok && b.ok) << a.message << b.message;
  const double diff = std::max({std::abs(a.at_tf.q1 - b.at_tf.q1), std::abs(a.at_tf.q2 - b.at_tf.q2),
                                std::abs(a.at_tf.dq1 - b.at_tf.dq1), std::abs(a.at_tf.dq2 - b.at_tf.dq2)});
  EXPECT_LT(diff, 1e-8);
  EXPECT_GT(diff, 0.0);  // two methods, not one run twice
}

// 6. Failures are reported, never thrown or crashed on.
TEST(Reference, FailuresAreReported) {
  const PendubotModel model = CaseAModel();
  Harmonics<double> h = PaperHarmonics();
  h.a[1] = std::numeric_limits<double>::quiet_NaN();
  const ReferenceRun nan_run = SimulateReference(model, h, kRest, 0.0, 0.01, ReferenceOptions{});
  EXPECT_FALSE(nan_run.ok);
  EXPECT_NE(nan_run.message.find("CV_"), std::string::npos) << nan_run.message;
  EXPECT_NE(nan_run.message.find("t = "), std::string::npos) << nan_run.message;

  ReferenceOptions few;
  few.max_steps = 5;
  const ReferenceRun short_run = SimulateReference(model, PaperHarmonics(), kRest, 0.0, 0.0, few);
  EXPECT_FALSE(short_run.ok);
  EXPECT_NE(short_run.message.find("CV_TOO_MUCH_WORK"), std::string::npos) << short_run.message;

  // The budget covers the whole horizon, not each output interval: dense sampling does not reset it.
  ReferenceOptions budget;
  budget.max_steps = 50;
  const ReferenceRun dense = SimulateReference(model, PaperHarmonics(), kRest, 0.0, 1e-3, budget);
  EXPECT_FALSE(dense.ok);
  EXPECT_NE(dense.message.find("CV_TOO_MUCH_WORK"), std::string::npos) << dense.message;

  Harmonics<double> bad_w = PaperHarmonics();
  bad_w.w = 0.0;
  const ReferenceRun w_run = SimulateReference(model, bad_w, kRest, 1.0, 0.01, ReferenceOptions{});
  EXPECT_FALSE(w_run.ok);
  EXPECT_FALSE(w_run.message.empty());

  const ReferenceRun closed = SimulateClosedLoop(model, h, kRest, CaseC(), 5.0, 3.0, 0.01, ReferenceOptions{});
  EXPECT_FALSE(closed.ok);
  EXPECT_NE(closed.message.find("CV_"), std::string::npos) << closed.message;

  EXPECT_THROW(ObserverGainByRule(model, h, kRest, 3.0, 2.0, ReferenceOptions{}), std::runtime_error);
}

// ---- n-link chains: the same physics for three links (each passive pattern) and four ----

const char* const kChainCases[] = {"three_link_passive_last", "three_link_passive_middle", "three_link_passive_first",
                                   "four_link_passive_third"};

// A fixed theta inside the case's bounds that moves every joint.
std::vector<double> ChainTheta(const Case& c) {
  std::vector<double> theta(c.layout.num_free());
  theta[0] = 4.5;
  for (size_t j = 1; j < theta.size(); ++j) theta[j] = 1.2 * std::sin(1.3 * double(j)) + 0.4;
  return theta;
}

template <int N>
void CheckChainPhysics(const Case& c, ReferenceMethod method) {
  SCOPED_TRACE(c.name + " by " + ToString(method));
  ReferenceOptions defaults;
  defaults.method = method;
  const ChainModel<N> model(c.model);
  auto state = [](const std::vector<double>& q, const std::vector<double>& dq) {
    ChainState<double, N> x;
    for (int j = 0; j < N; ++j) {
      x.q[j] = q[j];
      x.dq[j] = dq[j];
    }
    return x;
  };
  // 1. Free motion for 10 s: E and L constant.
  {
    ReferenceOptions tight = defaults;
    tight.rtol = 1e-13;
    tight.atol = 1e-15;
    JointHarmonics<double> zero = c.layout.ExpandJoints(ChainTheta(c).data());
    for (int s = 0; s < zero.joints; ++s)
      for (int i = 0; i < zero.joint[s].d; ++i) zero.joint[s].a[i] = 0;
    std::vector<double> x0(2 * N);
    for (int j = 0; j < N; ++j) {
      x0[j] = 0.4 * j - 0.3;
      x0[N + j] = 1.0 - 0.6 * j;
    }
    const ChainReferenceRun run = SimulateChainReference(c.model, zero, x0, 10.0, 0.01, tight);
    ASSERT_TRUE(run.ok) << run.message;
    const auto s0 = run.samples.front();
    const double e0 = model.KineticEnergy(state(s0.q, s0.dq)), l0 = model.AngularMomentum(state(s0.q, s0.dq));
    double de = 0, dl = 0;
    for (const Sample& s : run.samples) {
      de = std::max(de, std::abs(model.KineticEnergy(state(s.q, s.dq)) - e0));
      dl = std::max(dl, std::abs(model.AngularMomentum(state(s.q, s.dq)) - l0));
    }
    EXPECT_GT(e0, 0.5);
    EXPECT_LT(de, 1e-10 * e0);  // relative: four links carry more energy
    EXPECT_LT(dl, 1e-10 * std::max(1.0, std::abs(l0)));
    EXPECT_NEAR(run.samples.back().t, 10.0, 1e-12);
  }
  // 2-4. Under the controller from rest, on a grid with tf on it.
  const std::vector<double> theta = ChainTheta(c);
  const JointHarmonics<double> h = c.layout.ExpandJoints(theta.data());
  const double tf = 2 * M_PI / h.joint[0].w;
  constexpr int kIntervals = 20000;
  const double dt = tf / kIntervals;
  std::vector<double> x0(c.start_q);
  x0.insert(x0.end(), c.start_dq.begin(), c.start_dq.end());
  const ChainReferenceRun run = SimulateChainReference(c.model, h, x0, 0.0, dt, defaults);
  ASSERT_TRUE(run.ok) << run.message;
  ASSERT_EQ(run.samples.size(), size_t(kIntervals + 1));
  std::vector<double> power, tau1;
  for (const Sample& s : run.samples) {
    double p = 0;
    for (int j = 0; j < N; ++j) {
      if (!model.active(j)) {
        EXPECT_EQ(s.tau[j], 0.0);
      }
      p += s.tau[j] * s.dq[j];
    }
    power.push_back(p);
    tau1.push_back(s.tau[0]);
  }
  // The torque jumps to zero at tf: use the left limit there.
  power.back() = power[power.size() - 2] + (power[power.size() - 2] - power[power.size() - 3]);
  tau1.back() = tau1[tau1.size() - 2] + (tau1[tau1.size() - 2] - tau1[tau1.size() - 3]);
  const std::vector<double> work = CumulativeSimpson(power, dt), impulse = CumulativeSimpson(tau1, dt);
  double peak_work = 0, err_work = 0, peak_l = 0, err_l = 0;
  for (size_t j = 0; j < work.size(); ++j) {
    const auto& s = run.samples[2 * j];
    const auto x = state(s.q, s.dq);
    peak_work = std::max(peak_work, std::abs(work[j]));
    err_work = std::max(err_work, std::abs(work[j] - model.KineticEnergy(x)));
    peak_l = std::max(peak_l, std::abs(model.AngularMomentum(x)));
    err_l = std::max(err_l, std::abs(impulse[j] - model.AngularMomentum(x)));
  }
  // 2. Work of the active torques equals the change of E (E(0) = 0 from rest).
  EXPECT_GT(peak_work, 0.1);
  EXPECT_LT(err_work, 1e-6 * peak_work);
  // 3. L(t) - L(0) = integral of tau_1: zero all along when joint 1 is passive.
  if (model.active(0)) {
    EXPECT_GT(peak_l, 0.1);
    EXPECT_LT(err_l, 1e-6 * peak_l);
  } else {
    EXPECT_LT(peak_l, 1e-9);
  }
  // 4. The passive joints' equations (M q'' + H)_j = 0, q'' by central differences of the samples.
  double worst = 0, scale = 0;
  for (size_t k = 1; k + 1 < run.samples.size(); ++k) {
    const auto& s = run.samples[k];
    const auto x = state(s.q, s.dq);
    const auto m = model.Inertia(x.q);
    const auto hc = model.Coriolis(x);
    std::array<double, N> ddq;
    for (int j = 0; j < N; ++j) ddq[j] = (run.samples[k + 1].dq[j] - run.samples[k - 1].dq[j]) / (2 * dt);
    for (int j = 0; j < N; ++j) {
      double lhs = hc[j];
      for (int l = 0; l < N; ++l) lhs += m[j][l] * ddq[l];
      if (!model.active(j))
        worst = std::max(worst, std::abs(lhs));
      else
        scale = std::max(scale, std::abs(s.tau[j]));
    }
  }
  EXPECT_GT(scale, 0.5);
  EXPECT_LT(worst, 1e-6 * scale);
}

TEST(ChainReference, EnergyWorkMomentumAndPassiveJointsForEveryPattern) {
  for (const char* name : kChainCases) {
    const Case c = LoadCase(std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/cases/" + name + ".toml");
    ASSERT_GE(c.links(), 2);
    for (ReferenceMethod method : kEveryMethod) {
      if (c.model.links == 3)
        CheckChainPhysics<3>(c, method);
      else
        CheckChainPhysics<4>(c, method);
    }
  }
}

// The verification pair's check figure: Runge-Kutta-Fehlberg 7(8), a one-step code of another
// library, agrees with BDF and Adams-Moulton to the tolerance's order on the open loop, on the closed
// loop with the observer and Case C's stepped disturbance (restarts at every step), and on a
// chain, and is none of them run twice.
TEST(Reference, RungeKuttaAgreesWithCvodesToTheTolerance) {
  const PendubotModel m = CaseAModel();
  auto max_diff = [](const State<double>& a, const State<double>& b) {
    return std::max({std::abs(a.q1 - b.q1), std::abs(a.q2 - b.q2), std::abs(a.dq1 - b.dq1), std::abs(a.dq2 - b.dq2)});
  };
  ReferenceOptions rk;
  rk.method = ReferenceMethod::kRungeKutta78;
  for (ReferenceMethod cvodes : {ReferenceMethod::kBdf, ReferenceMethod::kAdams}) {
    SCOPED_TRACE(ToString(cvodes));
    ReferenceOptions cv;
    cv.method = cvodes;
    const ReferenceRun a = SimulateReference(m, PaperHarmonics(), kRest, 2.0, 0.01, cv);
    const ReferenceRun b = SimulateReference(m, PaperHarmonics(), kRest, 2.0, 0.01, rk);
    ASSERT_TRUE(a.ok && b.ok) << a.message << b.message;
    ASSERT_EQ(a.samples.size(), b.samples.size());
    EXPECT_LT(max_diff(a.at_tf, b.at_tf), 1e-8);
    EXPECT_GT(max_diff(a.at_tf, b.at_tf), 0.0);
    EXPECT_LT(max_diff(a.at_end, b.at_end), 1e-8);

    const Case c = LoadCase(std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/cases/case_c.toml");
    ASSERT_FALSE(c.disturbance.empty());
    const double gain = 20.0;
    const ReferenceRun ca = SimulateClosedLoop(m, PaperHarmonics(), kRest, c.disturbance, gain, 5.0, 0.05, cv);
    const ReferenceRun cb = SimulateClosedLoop(m, PaperHarmonics(), kRest, c.disturbance, gain, 5.0, 0.05, rk);
    ASSERT_TRUE(ca.ok && cb.ok) << ca.message << cb.message;
    EXPECT_LT(max_diff(ca.at_end, cb.at_end), 1e-7);
    EXPECT_LT(std::abs(ca.samples.back().d_hat1 - cb.samples.back().d_hat1), 1e-7);
  }
  const Case chain = LoadCase(std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/cases/three_link_passive_last.toml");
  const JointHarmonics<double> h = chain.layout.ExpandJoints(ChainTheta(chain).data());
  std::vector<double> x0(chain.start_q);
  x0.insert(x0.end(), chain.start_dq.begin(), chain.start_dq.end());
  const ChainReferenceRun a = SimulateChainReference(chain.model, h, x0, 0.0, 0.0, ReferenceOptions{});
  const ChainReferenceRun b = SimulateChainReference(chain.model, h, x0, 0.0, 0.0, rk);
  ASSERT_TRUE(a.ok && b.ok) << a.message << b.message;
  double diff = 0;
  for (size_t j = 0; j < a.at_tf.size(); ++j) diff = std::max(diff, std::abs(a.at_tf[j] - b.at_tf[j]));
  EXPECT_LT(diff, 1e-8);
  EXPECT_GT(diff, 0.0);
}

// The Runge-Kutta engine's failures are statuses with its name and the time, as CVODES's are.
TEST(Reference, RungeKuttaFailuresAreReported) {
  const PendubotModel model = CaseAModel();
  ReferenceOptions rk;
  rk.method = ReferenceMethod::kRungeKutta78;
  Harmonics<double> h = PaperHarmonics();
  h.a[1] = std::numeric_limits<double>::quiet_NaN();
  const ReferenceRun nan_run = SimulateReference(model, h, kRest, 0.0, 0.01, rk);
  EXPECT_FALSE(nan_run.ok);
  EXPECT_NE(nan_run.message.find("Runge-Kutta-Fehlberg 7(8)"), std::string::npos) << nan_run.message;
  EXPECT_NE(nan_run.message.find("t = "), std::string::npos) << nan_run.message;
  ReferenceOptions few = rk;
  few.max_steps = 5;
  const ReferenceRun short_run = SimulateReference(model, PaperHarmonics(), kRest, 0.0, 0.0, few);
  EXPECT_FALSE(short_run.ok);
  EXPECT_NE(short_run.message.find("max_steps"), std::string::npos) << short_run.message;
  const ReferenceRun closed = SimulateClosedLoop(model, PaperHarmonics(), kRest, Disturbance{}, 1e150, 1.0, 0.0, rk);
  EXPECT_FALSE(closed.ok);  // a gain no step can follow: the step shrinks below the time's resolution
  EXPECT_FALSE(closed.message.empty());
}

TEST(Reference, AnyTorqueWithBreaksMatchesTheHarmonics) {
  // The same Fourier torque given as a function, with and without restarts inside (0, tf): the
  // states agree with the harmonic path (restarts perturb at the level of rtol, grown over the
  // horizon), and the torque is cut at tf.
  const PendubotModel model = CaseAModel();
  const Harmonics<double> h = PaperHarmonics();
  const double tf = 2 * M_PI / h.w;
  const std::function<double(double)> u = [&](double t) { return FourierTorque(h, t); };
  const ReferenceRun a = SimulateReference(model, h, kRest, 2.0, 0.1, ReferenceOptions{});
  for (const std::vector<double>& breaks : {std::vector<double>{}, std::vector<double>{0.1, 0.5, 0.9, tf}}) {
    const ReferenceRun b = SimulateReferenceTorque(model, u, tf, breaks, kRest, 2.0, 0.1, ReferenceOptions{});
    ASSERT_TRUE(b.ok) << b.message;
    EXPECT_NEAR(b.at_tf.q1, a.at_tf.q1, 1e-8);
    EXPECT_NEAR(b.at_tf.dq2, a.at_tf.dq2, 1e-8);
    EXPECT_NEAR(b.at_end.q2, a.at_end.q2, 1e-8);
    ASSERT_EQ(a.samples.size(), b.samples.size());
    EXPECT_EQ(b.samples.back().tau[0], 0.0);  // past tf
  }
  EXPECT_FALSE(SimulateReferenceTorque(model, u, -1.0, {}, kRest, 0.0, 0.0, ReferenceOptions{}).ok);
}

TEST(ChainReference, ClosedLoopWithoutDisturbanceIsTheOpenLoopAndAJointDisturbanceMovesIt) {
  const Case c = LoadCase(std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/cases/three_link_passive_middle.toml");
  const std::vector<double> theta = ChainTheta(c);
  const JointHarmonics<double> h = c.layout.ExpandJoints(theta.data());
  std::vector<double> x0(c.start_q);
  x0.insert(x0.end(), c.start_dq.begin(), c.start_dq.end());
  const ChainReferenceRun open = SimulateChainReference(c.model, h, x0, 4.0, 0.1, ReferenceOptions{});
  const ChainReferenceRun none =
      SimulateChainClosedLoop(c.model, h, x0, Disturbance{}, 1, 4.0, 0.1, ReferenceOptions{});
  ASSERT_TRUE(open.ok && none.ok) << open.message << none.message;
  EXPECT_EQ(open.at_tf, none.at_tf);  // bit for bit
  EXPECT_EQ(open.at_end, none.at_end);
  // A pulse at joint 3 after tf: the state at tf is unchanged, the end is not, and d is sampled.
  const double tf = 2 * M_PI / h.joint[0].w;
  Disturbance pulse;
  pulse.terms = {{DisturbanceTerm::Kind::kStep, 0.5}, {DisturbanceTerm::Kind::kStep, -0.5}};
  pulse.terms[0].start_s = tf + 0.2;
  pulse.terms[1].start_s = tf + 0.4;
  const ChainReferenceRun hit = SimulateChainClosedLoop(c.model, h, x0, pulse, 3, tf + 1.0, 0.1, ReferenceOptions{});
  ASSERT_TRUE(hit.ok) << hit.message;
  const ChainReferenceRun base = SimulateChainReference(c.model, h, x0, tf + 1.0, 0.1, ReferenceOptions{});
  ASSERT_TRUE(base.ok) << base.message;
  EXPECT_EQ(hit.at_tf, base.at_tf);
  EXPECT_GT(std::abs(hit.at_end[2] - base.at_end[2]), 1e-3);
  bool sampled = false;
  for (const Sample& s : hit.samples) sampled = sampled || s.d1 == 0.5;
  EXPECT_TRUE(sampled);
  EXPECT_FALSE(SimulateChainClosedLoop(c.model, h, x0, pulse, 4, 4.0, 0.1, ReferenceOptions{}).ok);
}

TEST(ChainReference, ClosedLoopOnAMismatchedTwoLinkChainMatchesThePaperArmsClosedLoop) {
  const Case c = LoadCase(std::string(PENDUBENCH_SOURCE_DIR) + "/experiments/cases/case_a.toml");
  const std::vector<double> theta = c.layout.midpoint();
  ModelParams truth = LumpedFromChain(c.model);
  truth.a1 *= 1.03;
  truth.a2 *= 0.96;
  truth.a3 *= 1.05;
  const PendubotModel arm(LumpedFromChain(c.model)), plant(truth);
  Disturbance d;
  d.terms = {{DisturbanceTerm::Kind::kConstant, 0.2}, {DisturbanceTerm::Kind::kStep, 0.5}};
  d.terms[1].start_s = 0.7;
  const ReferenceRun paper = SimulateClosedLoop(arm, c.layout.Expand(theta.data()), State<double>{}, d, 0.0, 3.0, 0.0,
                                                ReferenceOptions{}, &plant);
  const ChainReferenceRun chain =
      SimulateChainClosedLoop(ChainFromLumped(truth), c.layout.ExpandJoints(theta.data()), std::vector<double>(4, 0.0),
                              d, 1, 3.0, 0.0, ReferenceOptions{});
  ASSERT_TRUE(paper.ok && chain.ok) << paper.message << chain.message;
  const double paper_end[] = {paper.at_end.q1, paper.at_end.q2, paper.at_end.dq1, paper.at_end.dq2};
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(chain.at_end[k], paper_end[k], 1e-8) << k;
}

}  // namespace
}  // namespace pendubench
