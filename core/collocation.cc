#include "core/collocation.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <type_traits>

namespace pendubench {
namespace {

constexpr double kNoBound = 1e20;  // Ipopt treats |bound| >= 1e19 as none

std::string Text(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// The Pendubot's right-hand side for any scalar (model.h's DerivativeSC is the one piece of math).
struct PendubotRhs {
  PendubotModel model;
  template <typename T>
  void operator()(const T* x, const T& u, T* dx) const {
    const State<T> s = model.Derivative(State<T>{x[0], x[1], x[2], x[3]}, u);
    dx[0] = s.q1;
    dx[1] = s.q2;
    dx[2] = s.dq1;
    dx[3] = s.dq2;
  }
};

}  // namespace

Dynamics PendubotDynamics(const PendubotModel& model) { return MakeDynamics(4, PendubotRhs{model}); }

const char* ToString(CollocationObjective o) {
  switch (o) {
    case CollocationObjective::kEffort: return "effort";
    case CollocationObjective::kTime: return "time";
    case CollocationObjective::kFeasible: return "feasible";
  }
  return "unknown";
}

CollocationObjective CollocationObjectiveFromString(std::string_view s) {
  for (auto o : {CollocationObjective::kEffort, CollocationObjective::kTime, CollocationObjective::kFeasible})
    if (s == ToString(o)) return o;
  throw std::invalid_argument("objective: '" + std::string(s) + "' is not one of effort, time, feasible");
}

void CollocationSpec::Validate(int states) const {
  auto fail = [](const std::string& field, const std::string& what) {
    throw std::invalid_argument("collocation: " + field + ": " + what);
  };
  if (states < 1 || states > kMaxCollocationStates)
    fail("states", "must be in 1.." + std::to_string(kMaxCollocationStates) + ", got " + std::to_string(states));
  if (intervals < 2 || intervals > 100000) fail("intervals", "must be in 2..100000, got " + std::to_string(intervals));
  if (!(std::isfinite(tf_s) && tf_s > 0)) fail("tf_s", "must be a finite time > 0 s, got " + Text(tf_s));
  if (objective == CollocationObjective::kTime) {
    if (!(std::isfinite(tf_min_s) && tf_min_s > 0 && std::isfinite(tf_max_s) && tf_min_s < tf_max_s))
      fail("tf_min_s, tf_max_s",
           "must satisfy 0 < tf_min_s < tf_max_s, finite; got " + Text(tf_min_s) + ", " + Text(tf_max_s));
    if (!std::isfinite(umax_nm)) fail("umax_nm", "the time objective needs a finite torque bound");
  }
  if (!(umax_nm > 0)) fail("umax_nm", "must be > 0 N m (infinity: unbounded), got " + Text(umax_nm));
  if (static_cast<int>(start.size()) != states || static_cast<int>(target.size()) != states)
    fail("start, target", "need " + std::to_string(states) + " components each");
  for (size_t i = 0; i < start.size(); ++i)
    if (!std::isfinite(start[i]) || !std::isfinite(target[i])) fail("start, target", "must be finite");
}

HermiteSimpson::HermiteSimpson(Dynamics dynamics, CollocationSpec spec)
    : dyn_(std::move(dynamics)), spec_(std::move(spec)), n_(dyn_.states) {
  spec_.Validate(n_);
  if (!dyn_.f || !dyn_.f_jet) throw std::invalid_argument("collocation: dynamics: both functions are needed");
}

void HermiteSimpson::VariableBounds(double* lower, double* upper) const {
  const int nv = num_variables(), big_n = spec_.intervals;
  std::fill(lower, lower + nv, -kNoBound);
  std::fill(upper, upper + nv, kNoBound);
  const double umax = std::isfinite(spec_.umax_nm) ? spec_.umax_nm : kNoBound;
  for (int k = 0; k <= big_n; ++k) {
    lower[torque_index(k)] = -umax;
    upper[torque_index(k)] = umax;
    if (k < big_n) {
      lower[midpoint_torque_index(k)] = -umax;
      upper[midpoint_torque_index(k)] = umax;
    }
  }
  for (int i = 0; i < n_; ++i) {
    lower[state_index(0) + i] = upper[state_index(0) + i] = spec_.start[i];
    lower[state_index(big_n) + i] = upper[state_index(big_n) + i] = spec_.target[i];
  }
  if (free_tf()) {
    lower[tf_index()] = spec_.tf_min_s;
    upper[tf_index()] = spec_.tf_max_s;
  }
}

// The integral of the square of the quadratic through (u0, uc, u1) over an interval of length h:
// h/15 (2 u0^2 + 8 uc^2 + 2 u1^2 + 2 u0 uc + 2 uc u1 - u0 u1) (the Gram matrix of the Lagrange
// basis at 0, 1/2, 1).
double HermiteSimpson::Effort(const double* z) const {
  const double h = tf(z) / spec_.intervals;
  double sum = 0;
  for (int k = 0; k < spec_.intervals; ++k) {
    const double u0 = z[torque_index(k)], uc = z[midpoint_torque_index(k)], u1 = z[torque_index(k + 1)];
    sum += 2 * u0 * u0 + 8 * uc * uc + 2 * u1 * u1 + 2 * u0 * uc + 2 * uc * u1 - u0 * u1;
  }
  return h / 15.0 * sum;
}

double HermiteSimpson::Objective(const double* z) const {
  switch (spec_.objective) {
    case CollocationObjective::kFeasible: return 0.0;
    case CollocationObjective::kTime: return tf(z);
    case CollocationObjective::kEffort: return Effort(z);
  }
  return 0.0;
}

void HermiteSimpson::ObjectiveGradient(const double* z, double* grad) const {
  std::fill(grad, grad + num_variables(), 0.0);
  if (spec_.objective == CollocationObjective::kFeasible) return;
  if (spec_.objective == CollocationObjective::kTime) {
    grad[tf_index()] = 1.0;
    return;
  }
  const double s = tf(z) / spec_.intervals / 15.0;
  for (int k = 0; k < spec_.intervals; ++k) {
    const double u0 = z[torque_index(k)], uc = z[midpoint_torque_index(k)], u1 = z[torque_index(k + 1)];
    grad[torque_index(k)] += s * (4 * u0 + 2 * uc - u1);
    grad[midpoint_torque_index(k)] += s * (16 * uc + 2 * u0 + 2 * u1);
    grad[torque_index(k + 1)] += s * (4 * u1 + 2 * uc - u0);
  }
}

template <typename T>
void HermiteSimpson::IntervalDefect(const T* xk, const T* xk1, const T& uk, const T& uc, const T& uk1, const T& h,
                                    T* d) const {
  T fk[kMaxCollocationStates], fk1[kMaxCollocationStates], xc[kMaxCollocationStates], fc[kMaxCollocationStates];
  auto rhs = [this](const T* x, const T& u, T* dx) {
    if constexpr (std::is_same_v<T, double>)
      dyn_.f(x, u, dx);
    else
      dyn_.f_jet(x, u, dx);
  };
  rhs(xk, uk, fk);
  rhs(xk1, uk1, fk1);
  for (int i = 0; i < n_; ++i) xc[i] = 0.5 * (xk[i] + xk1[i]) + h / 8.0 * (fk[i] - fk1[i]);
  rhs(xc, uc, fc);
  for (int i = 0; i < n_; ++i) d[i] = xk1[i] - xk[i] - h / 6.0 * (fk[i] + 4.0 * fc[i] + fk1[i]);
}

bool HermiteSimpson::Defects(const double* z, double* c) const {
  const double h = tf(z) / spec_.intervals;
  bool finite = true;
  for (int k = 0; k < spec_.intervals; ++k) {
    IntervalDefect<double>(z + state_index(k), z + state_index(k + 1), z[torque_index(k)], z[midpoint_torque_index(k)],
                           z[torque_index(k + 1)], h, c + n_ * k);
    for (int i = 0; i < n_; ++i) finite = finite && std::isfinite(c[n_ * k + i]);
  }
  return finite;
}

// Each interval's n rows are dense over its local variables, in the order x_k, x_{k+1}, u_k,
// u_{k+1/2}, u_{k+1}, tf (the Jet's components).
int HermiteSimpson::local_variables() const { return 2 * n_ + 3 + (free_tf() ? 1 : 0); }

void HermiteSimpson::LocalVariables(const double* z, int k, double* w, int* global) const {
  int j = 0;
  for (int i = 0; i < n_; ++i) global[j++] = state_index(k) + i;
  for (int i = 0; i < n_; ++i) global[j++] = state_index(k + 1) + i;
  global[j++] = torque_index(k);
  global[j++] = midpoint_torque_index(k);
  global[j++] = torque_index(k + 1);
  if (free_tf()) global[j++] = tf_index();
  if (w != nullptr)
    for (int i = 0; i < j; ++i) w[i] = z[global[i]];
}

void HermiteSimpson::LocalJetDefects(const double* w, IntervalJet* d) const {
  IntervalJet xk[kMaxCollocationStates], xk1[kMaxCollocationStates];
  for (int i = 0; i < n_; ++i) {
    xk[i] = IntervalJet(w[i], i);
    xk1[i] = IntervalJet(w[n_ + i], n_ + i);
  }
  const IntervalJet uk(w[2 * n_], 2 * n_), uc(w[2 * n_ + 1], 2 * n_ + 1), uk1(w[2 * n_ + 2], 2 * n_ + 2);
  const IntervalJet h = free_tf() ? IntervalJet(w[2 * n_ + 3], 2 * n_ + 3) / double(spec_.intervals)
                                  : IntervalJet(spec_.tf_s / spec_.intervals);
  IntervalDefect<IntervalJet>(xk, xk1, uk, uc, uk1, h, d);
}

int HermiteSimpson::jacobian_nonzeros() const { return spec_.intervals * n_ * local_variables(); }

void HermiteSimpson::JacobianStructure(int* rows, int* cols) const {
  const int m = local_variables();
  int global[kIntervalVariables];
  int e = 0;
  for (int k = 0; k < spec_.intervals; ++k) {
    LocalVariables(nullptr, k, nullptr, global);
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j < m; ++j, ++e) {
        rows[e] = n_ * k + i;
        cols[e] = global[j];
      }
  }
}

bool HermiteSimpson::DefectJacobian(const double* z, double* values) const {
  const int m = local_variables();
  double w[kIntervalVariables];
  int global[kIntervalVariables];
  IntervalJet d[kMaxCollocationStates];
  int e = 0;
  bool finite = true;
  for (int k = 0; k < spec_.intervals; ++k) {
    LocalVariables(z, k, w, global);
    LocalJetDefects(w, d);
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j < m; ++j) {
        values[e++] = d[i].v[j];
        finite = finite && std::isfinite(d[i].v[j]);
      }
  }
  return finite;
}

// The lower triangle of each interval's local block; blocks of neighbouring intervals share the
// knot between them, and Ipopt adds entries that repeat a position. The effort's (constant)
// Hessian lies inside the torque part of the same blocks.
int HermiteSimpson::hessian_nonzeros() const {
  const int m = local_variables();
  return spec_.intervals * m * (m + 1) / 2;
}

void HermiteSimpson::HessianStructure(int* rows, int* cols) const {
  const int m = local_variables();
  int global[kIntervalVariables];
  int e = 0;
  for (int k = 0; k < spec_.intervals; ++k) {
    LocalVariables(nullptr, k, nullptr, global);
    for (int a = 0; a < m; ++a)
      for (int b = 0; b <= a; ++b, ++e) {
        rows[e] = std::max(global[a], global[b]);
        cols[e] = std::min(global[a], global[b]);
      }
  }
}

bool HermiteSimpson::LagrangianHessian(const double* z, double objective_factor, const double* multipliers,
                                       double* values) const {
  const int m = local_variables();
  double w[kIntervalVariables], wp[kIntervalVariables];
  int global[kIntervalVariables];
  double hess[kIntervalVariables][kIntervalVariables];
  IntervalJet d[kMaxCollocationStates];
  // The gradient of lambda . d over the local variables, exact by Jets, at wp.
  auto gradient = [&](const double* lambda, double* g) {
    LocalJetDefects(wp, d);
    for (int j = 0; j < m; ++j) {
      g[j] = 0;
      for (int i = 0; i < n_; ++i) g[j] += lambda[i] * d[i].v[j];
    }
  };
  const double effort_scale =
      spec_.objective == CollocationObjective::kEffort ? objective_factor * spec_.tf_s / spec_.intervals / 15.0 : 0.0;
  int e = 0;
  bool finite = true;
  for (int k = 0; k < spec_.intervals; ++k) {
    LocalVariables(z, k, w, global);
    const double* lambda = multipliers + n_ * k;
    // Second derivatives by central differences of the exact gradient (step ~ cube root of the
    // machine epsilon), symmetrised.
    for (int j = 0; j < m; ++j) {
      const double step = 6e-6 * std::max(1.0, std::abs(w[j]));
      double gp[kIntervalVariables], gm[kIntervalVariables];
      std::copy(w, w + m, wp);
      wp[j] = w[j] + step;
      gradient(lambda, gp);
      wp[j] = w[j] - step;
      gradient(lambda, gm);
      for (int i = 0; i < m; ++i) hess[i][j] = (gp[i] - gm[i]) / (2 * step);
    }
    // The effort's quadratic form h/15 (2 u0^2 + 8 uc^2 + 2 u1^2 + 2 u0 uc + 2 uc u1 - u0 u1).
    const int u0 = 2 * n_, uc = 2 * n_ + 1, u1 = 2 * n_ + 2;
    const double q[3][3] = {{4, 2, -1}, {2, 16, 2}, {-1, 2, 4}};
    const int u[3] = {u0, uc, u1};
    for (int a = 0; a < m; ++a)
      for (int b = 0; b <= a; ++b) {
        double v = 0.5 * (hess[a][b] + hess[b][a]);
        for (int p = 0; p < 3; ++p)
          for (int r = 0; r < 3; ++r)
            if (u[p] == a && u[r] == b) v += effort_scale * q[p][r];
        values[e++] = v;
        finite = finite && std::isfinite(v);
      }
  }
  return finite;
}

double HermiteSimpson::Torque(const double* z, double t) const {
  const double t_end = tf(z);
  if (!(t >= 0.0 && t < t_end)) return 0.0;
  const double h = t_end / spec_.intervals;
  const int k = std::min(static_cast<int>(t / h), spec_.intervals - 1);
  const double s = t / h - k;  // in [0, 1]
  const double u0 = z[torque_index(k)], uc = z[midpoint_torque_index(k)], u1 = z[torque_index(k + 1)];
  return u0 * (2 * s - 1) * (s - 1) + uc * 4 * s * (1 - s) + u1 * s * (2 * s - 1);
}

void HermiteSimpson::StateAt(const double* z, double t, double* x) const {
  const double t_end = tf(z);
  const double h = t_end / spec_.intervals;
  const int k = std::clamp(static_cast<int>(t / h), 0, spec_.intervals - 1);
  const double s = std::clamp(t / h - k, 0.0, 1.0);
  const double* xk = z + state_index(k);
  const double* xk1 = z + state_index(k + 1);
  double fk[kMaxCollocationStates], fk1[kMaxCollocationStates];
  dyn_.f(xk, z[torque_index(k)], fk);
  dyn_.f(xk1, z[torque_index(k + 1)], fk1);
  const double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
  const double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
  for (int i = 0; i < n_; ++i) x[i] = h00 * xk[i] + h10 * h * fk[i] + h01 * xk1[i] + h11 * h * fk1[i];
}

std::vector<double> HermiteSimpson::Pack(const std::function<void(double, double*)>& state,
                                         const std::function<double(double)>& torque, double tf_s) const {
  std::vector<double> z(num_variables(), 0.0);
  const double h = tf_s / spec_.intervals;
  for (int k = 0; k <= spec_.intervals; ++k) {
    state(k * h, z.data() + state_index(k));
    z[torque_index(k)] = torque(k * h);
    if (k < spec_.intervals) z[midpoint_torque_index(k)] = torque((k + 0.5) * h);
  }
  if (free_tf()) z[tf_index()] = tf_s;
  return z;
}

std::vector<double> HermiteSimpson::KnotTimes(const double* z) const {
  std::vector<double> t(spec_.intervals + 1);
  for (int k = 0; k <= spec_.intervals; ++k) t[k] = tf(z) * k / spec_.intervals;
  return t;
}

double HermiteSimpson::PeakTorque(const double* z) const {
  double peak = 0;
  for (int k = 0; k <= spec_.intervals; ++k) {
    peak = std::max(peak, std::abs(z[torque_index(k)]));
    if (k < spec_.intervals) peak = std::max(peak, std::abs(z[midpoint_torque_index(k)]));
  }
  return peak;
}

HermiteSimpson PendubotTranscription(const Case& c, CollocationSpec spec) {
  spec.start = {c.start_q[0], c.start_q[1], c.start_dq[0], c.start_dq[1]};
  spec.target = {c.target_q[0], c.target_q[1], 0.0, 0.0};  // rest at qd (eq. 8)
  return HermiteSimpson(PendubotDynamics(PendubotModel(LumpedFromChain(c.model))), std::move(spec));
}

std::vector<double> StraightLineGuess(const Case& c, const HermiteSimpson& t, double tf_s) {
  const PendubotModel model(LumpedFromChain(c.model));
  const double d1 = c.target_q[0] - c.start_q[0], d2 = c.target_q[1] - c.start_q[1];
  // s = 3 tau^2 - 2 tau^3 starts and ends at rest; the start's own velocity is left to the solver.
  auto path = [&](double time, double* q, double* dq, double* ddq) {
    const double tau = time / tf_s;
    const double s = tau * tau * (3 - 2 * tau), ds = 6 * tau * (1 - tau) / tf_s, dds = (6 - 12 * tau) / (tf_s * tf_s);
    q[0] = c.start_q[0] + d1 * s, q[1] = c.start_q[1] + d2 * s;
    dq[0] = d1 * ds, dq[1] = d2 * ds;
    ddq[0] = d1 * dds, ddq[1] = d2 * dds;
  };
  auto state = [&](double time, double* x) {
    double q[2], dq[2], ddq[2];
    path(time, q, dq, ddq);
    x[0] = q[0], x[1] = q[1], x[2] = dq[0], x[3] = dq[1];
  };
  auto torque = [&](double time) {  // joint 1 of eq. 1: M11 q1'' + M12 q2'' + H1
    double q[2], dq[2], ddq[2];
    path(time, q, dq, ddq);
    const State<double> x{q[0], q[1], dq[0], dq[1]};
    const auto m = model.Inertia(x.q2);
    return m[0] * ddq[0] + m[1] * ddq[1] + model.Coriolis(x)[0];
  };
  return t.Pack(state, torque, tf_s);
}

std::vector<double> FourierGuess(const Case& c, const HermiteSimpson& t, const Harmonics<double>& h, double tf_s) {
  const PendubotModel model(LumpedFromChain(c.model));
  const double own_tf = 2 * M_PI / h.w;
  const double dt = own_tf / (2 * t.intervals());  // knots and midpoints
  const ReferenceRun run = SimulateReference(model, h, {c.start_q[0], c.start_q[1], c.start_dq[0], c.start_dq[1]}, 0.0, dt, ReferenceOptions{});
  if (!run.ok) throw std::runtime_error("Fourier guess: the reference run failed: " + run.message);
  // No gravity: q(t) = q_F(sigma t) solves eq. 1 under sigma^2 u_F(sigma t), so the stretched
  // Fourier trajectory is an exact solution for the new tf too.
  const double stretch = own_tf / tf_s;
  auto state = [&](double time, double* x) {  // the nearest sample (the grids coincide up to rounding)
    const double own = time * stretch;
    size_t j = std::min(run.samples.size() - 1, static_cast<size_t>(std::llround(own / dt)));
    const Sample& s = run.samples[j];
    x[0] = s.q[0], x[1] = s.q[1], x[2] = s.dq[0] * stretch, x[3] = s.dq[1] * stretch;
  };
  auto torque = [&](double time) {
    const double own = std::min(time * stretch, std::nextafter(own_tf, 0.0));
    return FourierTorque(h, own) * stretch * stretch;
  };
  return t.Pack(state, torque, tf_s);
}

CollocationCheck VerifyCollocation(const Case& c, const HermiteSimpson& t, const std::vector<double>& z,
                                   double sample_dt, const ReferenceOptions& options) {
  const PendubotModel model(LumpedFromChain(c.model));
  const double tf_s = t.tf(z.data());
  const std::function<double(double)> torque = [&](double time) { return t.Torque(z.data(), time); };
  const std::vector<double> knots = t.KnotTimes(z.data());
  const ReferenceRun run = SimulateReferenceTorque(model, torque, tf_s, knots, {c.start_q[0], c.start_q[1], c.start_dq[0], c.start_dq[1]}, 0.0, sample_dt, options);
  CollocationCheck check;
  TerminalReport& r = check.report;
  r.integrator = "cvodes";
  r.tf_s = tf_s;
  r.ok = run.ok;
  r.message = run.message;
  if (!run.ok) {
    r.ft = Problem::kFailureFitness;
    return check;
  }
  const State<double>& x = run.at_tf;
  r.q = {x.q1, x.q2};
  r.dq = {x.dq1, x.dq2};
  r.err_q = {x.q1 - c.target_q[0], x.q2 - c.target_q[1]};
  r.energy = model.KineticEnergy(x);
  r.ft = r.energy + c.beta[0] * r.err_q[0] * r.err_q[0] + c.beta[1] * r.err_q[1] * r.err_q[1];  // eq. 19
  // The interpolant's own effort (exact) and peak (on a fine grid: a quadratic can bulge between
  // its nodes).
  r.effort = t.Effort(z.data());
  const int fine = 16 * t.intervals();
  for (int j = 0; j < fine; ++j) r.peak_torque_nm = std::max(r.peak_torque_nm, std::abs(torque(tf_s * j / fine)));
  check.samples = run.samples;
  return check;
}

}  // namespace pendubench
