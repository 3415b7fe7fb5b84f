// Direct collocation of the free-control rest-to-rest problem: the torque is any function of time
// (within |u| <= umax), not a Fourier series. Hermite-Simpson in its compressed form (as in Drake's
// DirectCollocation and PSOPT): states and controls at the N + 1 knots, the controls also at the N
// interval midpoints, one defect per state component and interval. The optimum is a lower bound for
// every Fourier solution of the same case.
//
// Solver independent: it states the NLP (variables, bounds, objective, defects and their sparse
// Jacobian by forward-mode ceres::Jet); optimizers/collocation_ipopt.h solves it with Ipopt. The chain
// functions below take explicit inputs (the chain, start and target states), not a Case.
#pragma once

#include <ceres/jet.h>

#include <functional>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/fourier.h"
#include "core/model.h"
#include "core/problem_interface.h"
#include "core/reference.h"

namespace pendubench {

// An n-link chain has 2n states and one control per active joint (at least one joint is passive).
inline constexpr int kMaxCollocationStates = 2 * kMaxLinks;
inline constexpr int kMaxCollocationControls = kMaxLinks - 1;
// One interval's defects depend on x_k, x_{k+1}, u_k, u_{k+1/2}, u_{k+1} and tf.
inline constexpr int kIntervalVariables = 2 * kMaxCollocationStates + 3 * kMaxCollocationControls + 1;
using IntervalJet = ceres::Jet<double, kIntervalVariables>;
// Jet arithmetic costs its width: intervals are evaluated with the narrowest of these that holds
// their local variables (12: the Pendubot with tf free; 24: three links, or four with two
// controls; kIntervalVariables: every chain).
inline constexpr int kNarrowJet = 12, kMediumJet = 24;
template <int W>
using JetRhs =
    std::function<void(const ceres::Jet<double, W>* x, const ceres::Jet<double, W>* u, ceres::Jet<double, W>* dx)>;

// x' = f(x, u) with `controls` inputs u, for double and for the three Jet widths.
struct Dynamics {
  int states = 0;
  int controls = 1;
  std::function<void(const double* x, const double* u, double* dx)> f;
  JetRhs<kIntervalVariables> f_jet;
  JetRhs<kNarrowJet> f_jet_narrow;
  JetRhs<kMediumJet> f_jet_medium;
};

// From a functor with `template <class T> void operator()(const T* x, const T* u, T* dx) const`.
template <class F>
Dynamics MakeDynamics(int states, int controls, F f) {
  Dynamics d;
  d.states = states;
  d.controls = controls;
  d.f = [f](const double* x, const double* u, double* dx) { f(x, u, dx); };
  d.f_jet = [f](const IntervalJet* x, const IntervalJet* u, IntervalJet* dx) { f(x, u, dx); };
  using Narrow = ceres::Jet<double, kNarrowJet>;
  using Medium = ceres::Jet<double, kMediumJet>;
  d.f_jet_narrow = [f](const Narrow* x, const Narrow* u, Narrow* dx) { f(x, u, dx); };
  d.f_jet_medium = [f](const Medium* x, const Medium* u, Medium* dx) { f(x, u, dx); };
  return d;
}

// The Pendubot of eqs. 1-4 with x = (q1, q2, q1', q2') and tau1 = u, in the closed form of
// PendubotModel (ChainDynamics(ChainFromLumped(p)) is the same system by the chain's algebra).
Dynamics PendubotDynamics(const PendubotModel& model);

// A chain with x = (q_1..q_n, q_1'..q_n') and u = the torques of the active joints in ascending
// order (ChainParams::active()); the passive joints' torques are zero by construction.
// ChainModel<n>::Accelerations, the n chosen here once. Throws std::invalid_argument unless
// 2 <= n <= kMaxLinks.
Dynamics ChainDynamics(const ChainParams& chain);

enum class CollocationObjective {
  kEffort,    // minimise the integral of u^2 over [0, tf], tf fixed
  kTime,      // minimise tf (free, within [tf_min_s, tf_max_s]) under |u| <= umax
  kFeasible,  // zero: any torque meeting the defects and the boundary states
};
const char* ToString(CollocationObjective o);
// "effort" | "time" | "feasible"; throws std::invalid_argument naming what is allowed.
CollocationObjective CollocationObjectiveFromString(std::string_view s);

struct CollocationSpec {
  int intervals = 50;  // N: knots t_k = k tf / N, k = 0..N
  CollocationObjective objective = CollocationObjective::kEffort;
  double tf_s = 0;         // the fixed final time (effort, feasible); the initial guess (time)
  double tf_min_s = 0.05;  // time: bounds of the free tf
  double tf_max_s = 20.0;
  double umax_nm = std::numeric_limits<double>::infinity();  // |u_j| <= umax at knots and midpoints, every j
  // Time only: the objective becomes tf + effort_weight * sum_j integral (u_j / umax)^2 dt, a
  // regularisation of the singular arcs (where the minimum-time torque is not unique and the
  // discretisation's knots and midpoints chatter). Each control adds at most effort_weight * tf,
  // so the regularised optimum's tf exceeds the unregularised one by at most a factor
  // 1 + controls * effort_weight. 0: plain minimum time.
  double effort_weight = 0;
  std::vector<double> start, target;  // full states at t = 0 and t = tf (bounds of x_0 and x_N)

  // Throws std::invalid_argument naming the field and what is allowed.
  void Validate(int states, int controls = 1) const;
};

// Variables z: for each knot k = 0..N the block (x_k, u_k), followed for k < N by the midpoint
// controls u_{k+1/2}; then tf when it is free. Constraints: the defects of intervals 0..N-1, n each.
// With one control the layout is (x_k, u_k, u_{k+1/2}) per knot.
class HermiteSimpson {
 public:
  HermiteSimpson(Dynamics dynamics, CollocationSpec spec);  // validates

  const CollocationSpec& spec() const { return spec_; }
  int states() const { return n_; }
  int controls() const { return m_; }
  int intervals() const { return spec_.intervals; }
  bool free_tf() const { return spec_.objective == CollocationObjective::kTime; }
  int num_variables() const { return (n_ + 2 * m_) * spec_.intervals + n_ + m_ + (free_tf() ? 1 : 0); }
  int num_constraints() const { return n_ * spec_.intervals; }

  int state_index(int k) const { return k * (n_ + 2 * m_); }
  // Control j (0-based, j < controls()) at knot k and at the midpoint of interval k.
  int torque_index(int k, int j = 0) const { return k * (n_ + 2 * m_) + n_ + j; }
  int midpoint_torque_index(int k, int j = 0) const { return k * (n_ + 2 * m_) + n_ + m_ + j; }
  int tf_index() const { return free_tf() ? num_variables() - 1 : -1; }
  double tf(const double* z) const { return free_tf() ? z[tf_index()] : spec_.tf_s; }

  // Start and target states fixed; |u_j| <= umax; tf within its bounds; everything else free
  // (+-1e20, Ipopt's "no bound").
  void VariableBounds(double* lower, double* upper) const;

  // The integral of sum_j u_j^2 over [0, tf] of the interpolated controls, exact.
  double Effort(const double* z) const;
  // effort: the exact integral of the interpolated controls' squares; time: tf (plus the
  // regularisation, spec().effort_weight); feasible: 0.
  double Objective(const double* z) const;
  void ObjectiveGradient(const double* z, double* grad) const;

  // The defects x_{k+1} - x_k - h/6 (f_k + 4 f_c + f_{k+1}), x_c = (x_k + x_{k+1})/2 + h/8 (f_k - f_{k+1}),
  // f_c = f(x_c, u_{k+1/2}), h = tf / N; row n k + i. False if any is not finite.
  bool Defects(const double* z, double* c) const;
  // The defect Jacobian in triplet form: JacobianStructure gives (row, column) of each entry in
  // the order DefectJacobian fills the values.
  int jacobian_nonzeros() const;
  void JacobianStructure(int* rows, int* cols) const;
  bool DefectJacobian(const double* z, double* values) const;
  // The Hessian of the Lagrangian objective_factor * objective + multipliers . defects, lower
  // triangle in triplet form (repeated positions are to be added). Each interval's second
  // derivatives are central differences of its exact Jet gradient; the effort's are exact.
  int hessian_nonzeros() const;
  void HessianStructure(int* rows, int* cols) const;
  bool LagrangianHessian(const double* z, double objective_factor, const double* multipliers, double* values) const;

  // Control j of a solution: on each interval the quadratic through u_k, u_{k+1/2}, u_{k+1}; zero
  // outside [0, tf) (eq. 9).
  double Torque(const double* z, double t, int j = 0) const;
  // The state between knots: the cubic Hermite interpolant of x_k, x_{k+1}, f_k, f_{k+1} (the
  // scheme's own; it passes through x_c at the midpoint).
  void StateAt(const double* z, double t, double* x) const;
  // z from a state trajectory and controls sampled at the knots and midpoints over [0, tf_s]
  // (tf_s also fills the free tf). `controls` fills controls() values at time t.
  std::vector<double> Pack(const std::function<void(double t, double* x)>& state,
                           const std::function<void(double t, double* u)>& controls, double tf_s) const;
  // The same for one control; throws std::invalid_argument when controls() != 1.
  std::vector<double> Pack(const std::function<void(double t, double* x)>& state,
                           const std::function<double(double t)>& torque, double tf_s) const;
  // The knot times t_k, k = 0..N.
  std::vector<double> KnotTimes(const double* z) const;
  double PeakTorque(const double* z) const;  // max |u_j| over every control at knots and midpoints
  // The chattering measures of control j's node sequence (knots and midpoints in time order): its
  // total variation sum |u_{i+1} - u_i| in N m and the number of strict sign changes.
  double NodeVariation(const double* z, int j = 0) const;
  int NodeSignChanges(const double* z, int j = 0) const;
  // Zigzag: the nodes where the sequence turns (u_i - u_{i-1} and u_{i+1} - u_i of opposite signs)
  // with both steps larger than min_step_nm.
  int NodeReversals(const double* z, int j, double min_step_nm) const;

  // A literal name of the interpolation, for reports and file headers.
  static constexpr const char* kInterpolation = "hermite_simpson_quadratic";

 private:
  // Interval k's local variables (x_k, x_{k+1}, u_k, u_{k+1/2}, u_{k+1}, tf if free): values into w
  // (when not null) and their indices in z.
  int local_variables() const;
  void LocalVariables(const double* z, int k, double* w, int* global) const;
  template <int W>
  void LocalJetDefects(const double* w, ceres::Jet<double, W>* d) const;
  template <int W>
  bool DefectJacobianWith(const double* z, double* values) const;
  template <int W>
  bool LagrangianHessianWith(const double* z, double objective_factor, const double* multipliers, double* values) const;
  double TimeRegularisationFactor() const;  // effort_weight / umax^2 for time, else 0
  template <typename T>
  void IntervalDefect(const T* xk, const T* xk1, const T* uk, const T* uc, const T* uk1, const T& h, T* d) const;

  Dynamics dyn_;
  CollocationSpec spec_;
  int n_, m_;
  int jet_width_;  // kNarrowJet, kMediumJet or kIntervalVariables
};

// ---- the rest-to-rest problem of an n-link chain (the Pendubot: ChainFromLumped, n = 2) ----

// The chain's transcription; spec.start and spec.target hold 2n numbers each (q then q'; a
// rest-to-rest target has q' = 0). Throws std::invalid_argument on a bad spec.
HermiteSimpson ChainTranscription(const ChainParams& chain, CollocationSpec spec);

// The straight-line guess: q from start to target along a smoothstep in time, q' its derivative,
// the active joints' torques by the inverse dynamics M(q) q'' + H (the passive joints' equations
// are left to the solver).
std::vector<double> ChainStraightLineGuess(const ChainParams& chain, const HermiteSimpson& t, double tf_s);
// A guess from a Fourier torque per active joint (e.g. a `solve` output): its CVODES trajectory
// from spec.start and its torques, stretched in time from its own period onto tf_s. Throws
// std::runtime_error if CVODES fails.
std::vector<double> ChainFourierGuess(const ChainParams& chain, const HermiteSimpson& t,
                                      const JointHarmonics<double>& h, double tf_s);

// A solution's joint torques at time t: the interpolated controls at the active joints, exactly
// zero at the passive ones (n entries).
std::vector<double> JointTorques(const ChainParams& chain, const HermiteSimpson& t, const double* z, double time);

// The controls of a solution re-simulated by the CVODES chain reference from spec.start, restarted
// at every knot (the interpolant's derivative jumps there): the terminal report of eq. 19
// generalised (ft = E + sum_j beta_j (q_j - q_jd)^2, q_jd = spec.target's angles) by `options`
// in ft, the same with the Adams check setting in ft_check (the pair before VerificationPair), the
// interpolant's exact effort and its peak |u| on a fine grid, and the first run's trajectory
// every sample_dt.
struct CollocationCheck {
  TerminalReport report;
  std::vector<Sample> samples;
};
CollocationCheck VerifyChainCollocation(const ChainParams& chain, const HermiteSimpson& t, const std::vector<double>& z,
                                        std::span<const double> beta, double sample_dt,
                                        const ReferenceOptions& options);

// Shooting against the reference: Gauss-Newton on the terminal residual (q(tf) - q_target,
// q'(tf) - q'_target) of the CVODES run of a solution's interpolated torques, with respect to a
// smooth correction of its torque nodes (and tf where it is free). The correction of control j is
// sum_i c_ij sin(i pi t / tf), i = 1..modes, at every knot and midpoint, scaled down to nothing at
// nodes within saturation_band * umax of the bound (so |u| <= umax holds and bang arcs stay at
// the bound); each step is the least-norm one (relative tf and torque over its scale alike),
// halved until ft falls. The states in z are left as they are: what changes is the torque that
// is re-simulated, reported and written. Finite differences of the reference (one run per column)
// give the Jacobian: (modes * controls + free tf + 1) runs a step.
struct CollocationPolishOptions {
  int max_steps = 6;     // Gauss-Newton steps
  int modes = 0;         // sine modes per control; 0: 2 n + 2 for an n-link chain
  double target_ft = 0;  // stop once the BDF figure is at or below this (> 0)
  double saturation_band = 0.05;
  ReferenceOptions reference;  // the runs' settings (the verification's)

  void Validate() const;  // throws std::invalid_argument naming the field
};
struct CollocationPolish {
  std::vector<double> z;               // the solution with its polished torque nodes (and tf)
  int steps = 0;                       // accepted Gauss-Newton steps
  int reference_runs = 0;              // CVODES runs spent
  double ft_before = 0, ft_after = 0;  // the BDF figure of the torque given and of the one returned
  double max_change_nm = 0;            // the largest change of any torque node
  double tf_change_s = 0;              // tf returned - tf given (0 unless tf is free)
  std::string stopped;                 // "target", "no_progress", "max_steps", "reference_failed"
};
CollocationPolish PolishChainCollocation(const ChainParams& chain, const HermiteSimpson& t,
                                         const std::vector<double>& z, std::span<const double> beta,
                                         const CollocationPolishOptions& options);

}  // namespace pendubench
