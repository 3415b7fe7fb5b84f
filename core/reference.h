// The reference integrators, independent of the fast fixed-step one: SUNDIALS CVODES (BDF or
// Adams-Moulton, Newton with a dense linear solver) and Boost.Odeint's adaptive Runge-Kutta-Fehlberg
// 7(8), at tight tolerances. They verify every reported result (two of them, see
// VerificationSettings) and simulate horizons past tf. Each call creates its own state, so calls
// from several threads are safe.
#pragma once

#include <functional>
#include <span>
#include <string>
#include <vector>

#include "core/case.h"
#include "core/fourier.h"
#include "core/model.h"

namespace pendubench {

// The reference's method. CVODES BDF simulates trajectories and closed-loop horizons by default;
// a verification takes two figures from two independent methods at the same tolerances (see
// VerificationSettings), so their disagreement estimates the reference's own error (a tighter
// tolerance of one method would share its bias).
enum class ReferenceMethod {
  kBdf,           // CVODES, variable-order BDF (orders 1-5)
  kAdams,         // CVODES, variable-order Adams-Moulton (orders 1-12)
  kRungeKutta78,  // Boost.Odeint runge_kutta_fehlberg78 under its error controller (one-step)
};
const char* ToString(ReferenceMethod m);  // "bdf", "adams", "rk78"

struct ReferenceOptions {
  ReferenceMethod method = ReferenceMethod::kBdf;
  double rtol = 1e-12;       // relative tolerance
  double atol = 1e-14;       // absolute tolerance, every component
  long max_steps = 2000000;  // internal steps over the whole horizon before giving up (RK78: attempted steps)
};

// The two settings of every verification, at `base`'s tolerances: the reported figure by CVODES
// Adams-Moulton (ft) and the check figure by Runge-Kutta-Fehlberg 7(8) (ft_check). Two codes of
// different families (multistep, one-step) that share neither the fast integrator's scheme nor
// each other's error control; two figures straddling eps0 make a run marginal.
struct VerificationSettings {
  ReferenceOptions reported, check;
};
VerificationSettings VerificationPair(const ReferenceOptions& base);

// One sampled point of a simulated trajectory, per joint. At a jump (tf, a step's start) the
// recorded torques and d1 are the values from the jump on (right-continuous, like FourierTorque).
struct Sample {
  double t = 0;
  std::vector<double> q, dq;  // per joint, rad and rad/s
  std::vector<double> tau;    // torque applied at each joint by the controller, N m (zero at passive
                              // joints; with the observer, joint 1 gets u(t) - d_hat1)
  double d1 = 0;              // the true joint-1 disturbance (closed loop; 0 otherwise)
  double d_hat1 = 0;          // observer estimates (0 when the observer is off)
  double d_hat2 = 0;
};

struct ReferenceRun {
  bool ok = false;
  std::string message;          // why it failed (CVODES flag name and time), empty when ok
  State<double> at_tf;          // state at t = tf
  State<double> at_end;         // state at the end of the horizon
  std::vector<Sample> samples;  // every sample_dt from 0, plus exactly tf and the end
  double max_abs_dq2 = 0;       // max |q2'| over the sampled points
};

// Open loop, no disturbance: tau1 = u(t) of eq. 9 (zero from tf on), from x0 over
// [0, max(horizon_s, tf)]. Integration stops exactly at tf (the torque jumps there) and restarts.
// sample_dt <= 0: only tf and the end are sampled.
ReferenceRun SimulateReference(const PendubotModel& model, const Harmonics<double>& h, const State<double>& x0,
                               double horizon_s, double sample_dt, const ReferenceOptions& options);

// Open loop with any torque u(t) on [0, tf_s), zero from tf_s on, no disturbance (a collocation
// solution's interpolant). `breaks` are times in (0, tf_s) where u or a derivative of it jumps (the
// interpolant's knots): CVODES stops and restarts there, as at tf.
ReferenceRun SimulateReferenceTorque(const PendubotModel& model, const std::function<double(double)>& torque,
                                     double tf_s, const std::vector<double>& breaks, const State<double>& x0,
                                     double horizon_s, double sample_dt, const ReferenceOptions& options);

// Closed loop with the disturbance of the case and, when `observer_gain` > 0, the nonlinear
// disturbance observer of eqs. 20-22 (state z integrated with the plant; tau1' = tau1 - d_hat1, also
// after tf, where it is the only torque). observer_gain <= 0: observer off, tau1 = u(t) + nothing.
// `plant`: the true arm when it differs from `model` (model mismatch: the observer's M and H are
// the nominal model's, the motion the plant's); null: the plant is `model`. `estimate_d2` false:
// d_hat2 held at zero (the paper: d2 = 0), only d_hat1's state integrated.
ReferenceRun SimulateClosedLoop(const PendubotModel& model, const Harmonics<double>& h, const State<double>& x0,
                                const Disturbance& d, double observer_gain, double horizon_s, double sample_dt,
                                const ReferenceOptions& options, const PendubotModel* plant = nullptr,
                                bool estimate_d2 = true);

// The gain rule of the paper: c = margin * a3 * max|q2'| over the nominal (open-loop, undisturbed)
// trajectory up to the horizon, sampled every 1 ms. Throws std::runtime_error carrying the
// reference run's message (CVODES flag and time) when that run fails: a silent NaN or zero gain
// would switch the observer off.
double ObserverGainByRule(const PendubotModel& model, const Harmonics<double>& h, const State<double>& x0,
                          double horizon_s, double margin, const ReferenceOptions& options);

// ---- n-link chains (ChainModel), open loop ----

struct ChainReferenceRun {
  bool ok = false;
  std::string message;
  std::vector<double> at_tf, at_end;  // (q_1..q_n, q_1'..q_n')
  std::vector<Sample> samples;        // every sample_dt from 0, plus tf and the end (when sample_dt > 0)
};

// The chain from x0 = (q, q') under one series per active joint (zero from tf on) over
// [0, max(horizon_s, tf)], stopping exactly at tf. No disturbance, no observer.
ChainReferenceRun SimulateChainReference(const ChainParams& chain, const JointHarmonics<double>& h,
                                         std::span<const double> x0, double horizon_s, double sample_dt,
                                         const ReferenceOptions& options);

// The chain `plant` from x0 under one series per active joint (zero from tf on) plus the disturbance
// d(t) at `joint` (1-based; at every time, also after tf) over [0, max(horizon_s, tf)]: the open loop
// on a true arm that may differ from the one the series were designed on. No observer (eqs. 20-22 are
// the paper's arm's). Samples carry d(t) in d1.
ChainReferenceRun SimulateChainClosedLoop(const ChainParams& plant, const JointHarmonics<double>& h,
                                          std::span<const double> x0, const Disturbance& d, int joint, double horizon_s,
                                          double sample_dt, const ReferenceOptions& options);

// The chain from x0 under any torque per active joint on [0, tf_s) (torques[s] drives the s-th
// active joint of chain.active(); zero at passive joints and from tf_s on), over
// [0, max(horizon_s, tf_s)]: a collocation solution's interpolants. `breaks` are times in
// (0, tf_s) where a torque or a derivative of it jumps (the interpolant's knots): CVODES stops and
// restarts there, as at tf. No disturbance, no observer.
ChainReferenceRun SimulateChainReferenceTorque(const ChainParams& chain,
                                               std::span<const std::function<double(double)>> torques, double tf_s,
                                               const std::vector<double>& breaks, std::span<const double> x0,
                                               double horizon_s, double sample_dt, const ReferenceOptions& options);

}  // namespace pendubench
