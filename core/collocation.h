// Direct collocation of the free-control rest-to-rest problem: the torque is any function of time
// (within |u| <= umax), not a Fourier series. Hermite-Simpson in its compressed form (as in Drake's
// DirectCollocation and PSOPT): states and torque at the N + 1 knots, the torque also at the N
// interval midpoints, one defect per state component and interval. The optimum is a lower bound for every Fourier
// solution of the same case.
//
// Solver independent: it states the NLP (variables, bounds, objective, defects and their sparse
// Jacobian by forward-mode ceres::Jet); optimizers/collocation_ipopt.h solves it with Ipopt.
#pragma once

#include <ceres/jet.h>

#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "core/case.h"
#include "core/model.h"
#include "core/problem_interface.h"
#include "core/reference.h"

namespace pendubench {

inline constexpr int kMaxCollocationStates = 4;
// One interval's defects depend on x_k, x_{k+1}, u_k, u_{k+1/2}, u_{k+1} and tf.
inline constexpr int kIntervalVariables = 2 * kMaxCollocationStates + 4;
using IntervalJet = ceres::Jet<double, kIntervalVariables>;

// x' = f(x, u) with one scalar torque u, for double and for IntervalJet.
struct Dynamics {
  int states = 0;
  std::function<void(const double* x, double u, double* dx)> f;
  std::function<void(const IntervalJet* x, const IntervalJet& u, IntervalJet* dx)> f_jet;
};

// From a functor with `template <class T> void operator()(const T* x, const T& u, T* dx) const`.
template <class F>
Dynamics MakeDynamics(int states, F f) {
  Dynamics d;
  d.states = states;
  d.f = [f](const double* x, double u, double* dx) { f(x, u, dx); };
  d.f_jet = [f](const IntervalJet* x, const IntervalJet& u, IntervalJet* dx) { f(x, u, dx); };
  return d;
}

// The Pendubot of eqs. 1-4 with x = (q1, q2, q1', q2') and tau1 = u.
Dynamics PendubotDynamics(const PendubotModel& model);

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
  double umax_nm = std::numeric_limits<double>::infinity();  // |u| <= umax at knots and midpoints
  std::vector<double> start, target;                         // full states at t = 0 and t = tf (bounds of x_0 and x_N)

  // Throws std::invalid_argument naming the field and what is allowed.
  void Validate(int states) const;
};

// Variables z: for each knot k = 0..N the block (x_k, u_k), followed for k < N by the midpoint
// torque u_{k+1/2}; then tf when it is free. Constraints: the defects of intervals 0..N-1, n each.
class HermiteSimpson {
 public:
  HermiteSimpson(Dynamics dynamics, CollocationSpec spec);  // validates

  const CollocationSpec& spec() const { return spec_; }
  int states() const { return n_; }
  int intervals() const { return spec_.intervals; }
  bool free_tf() const { return spec_.objective == CollocationObjective::kTime; }
  int num_variables() const { return (n_ + 2) * spec_.intervals + n_ + 1 + (free_tf() ? 1 : 0); }
  int num_constraints() const { return n_ * spec_.intervals; }

  int state_index(int k) const { return k * (n_ + 2); }
  int torque_index(int k) const { return k * (n_ + 2) + n_; }
  int midpoint_torque_index(int k) const { return k * (n_ + 2) + n_ + 1; }
  int tf_index() const { return free_tf() ? num_variables() - 1 : -1; }
  double tf(const double* z) const { return free_tf() ? z[tf_index()] : spec_.tf_s; }

  // Start and target states fixed; |u| <= umax; tf within its bounds; everything else free
  // (+-1e20, Ipopt's "no bound").
  void VariableBounds(double* lower, double* upper) const;

  // The integral of u^2 over [0, tf] of the interpolated torque, exact.
  double Effort(const double* z) const;
  // effort: the exact integral of the interpolated torque's square; time: tf; feasible: 0.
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

  // The torque a solution defines: on each interval the quadratic through u_k, u_{k+1/2}, u_{k+1};
  // zero outside [0, tf) (eq. 9).
  double Torque(const double* z, double t) const;
  // The state between knots: the cubic Hermite interpolant of x_k, x_{k+1}, f_k, f_{k+1} (the
  // scheme's own; it passes through x_c at the midpoint).
  void StateAt(const double* z, double t, double* x) const;
  // z from a state trajectory and a torque sampled at the knots and midpoints over [0, tf_s]
  // (tf_s also fills the free tf).
  std::vector<double> Pack(const std::function<void(double t, double* x)>& state,
                           const std::function<double(double t)>& torque, double tf_s) const;
  // The knot times t_k, k = 0..N.
  std::vector<double> KnotTimes(const double* z) const;
  double PeakTorque(const double* z) const;  // max |u| at knots and midpoints

  // A literal name of the interpolation, for reports and file headers.
  static constexpr const char* kInterpolation = "hermite_simpson_quadratic";

 private:
  // Interval k's local variables (x_k, x_{k+1}, u_k, u_{k+1/2}, u_{k+1}, tf if free): values into w
  // (when not null) and their indices in z.
  int local_variables() const;
  void LocalVariables(const double* z, int k, double* w, int* global) const;
  void LocalJetDefects(const double* w, IntervalJet* d) const;
  template <typename T>
  void IntervalDefect(const T* xk, const T* xk1, const T& uk, const T& uc, const T& uk1, const T& h, T* d) const;

  Dynamics dyn_;
  CollocationSpec spec_;
  int n_;
};

// The Pendubot's rest-to-rest problem of a case, transcribed: start and target from the case
// (target at rest). Throws std::invalid_argument on a bad spec.
HermiteSimpson PendubotTranscription(const Case& c, CollocationSpec spec);

// The straight-line guess: q from start to target along a smoothstep in time, q' its derivative,
// u by the inverse dynamics of joint 1 (the passive joint's equation is left to the solver).
std::vector<double> StraightLineGuess(const Case& c, const HermiteSimpson& t, double tf_s);
// A guess from a Fourier torque (e.g. a `solve` output): its CVODES trajectory and its torque,
// stretched in time from its own period onto tf_s. Throws std::runtime_error if CVODES fails.
std::vector<double> FourierGuess(const Case& c, const HermiteSimpson& t, const Harmonics<double>& h, double tf_s);

// The torque of a solution re-simulated by the CVODES reference, restarted at every knot (the
// interpolant's derivative jumps there): the terminal report of eq. 19 at tf (ft, errors, peak
// |u| and effort over the sampled interpolant) and the trajectory every sample_dt.
struct CollocationCheck {
  TerminalReport report;
  std::vector<Sample> samples;
};
CollocationCheck VerifyCollocation(const Case& c, const HermiteSimpson& t, const std::vector<double>& z,
                                   double sample_dt, const ReferenceOptions& options);

}  // namespace pendubench
