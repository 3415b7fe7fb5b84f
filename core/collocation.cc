#include "core/collocation.h"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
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
  void operator()(const T* x, const T* u, T* dx) const {
    const State<T> s = model.Derivative(State<T>{x[0], x[1], x[2], x[3]}, u[0]);
    dx[0] = s.q1;
    dx[1] = s.q2;
    dx[2] = s.dq1;
    dx[3] = s.dq2;
  }
};

// The chain's right-hand side for any scalar: u[a] is the torque of the a-th active joint.
template <int N>
struct ChainRhs {
  ChainModel<N> model;
  int controls = 0;
  std::array<int, N> active{};  // 0-based joint of each control
  template <typename T>
  void operator()(const T* x, const T* u, T* dx) const {
    ChainState<T, N> s;
    for (int j = 0; j < N; ++j) {
      s.q[j] = x[j];
      s.dq[j] = x[N + j];
    }
    std::array<T, N> tau;
    tau.fill(T(0.0));
    for (int a = 0; a < controls; ++a) tau[active[a]] = u[a];
    const std::array<T, N> ddq = model.Accelerations(s, tau);
    for (int j = 0; j < N; ++j) {
      dx[j] = x[N + j];
      dx[N + j] = ddq[j];
    }
  }
};

// Calls f(std::integral_constant<int, n>) for the chain's n: the one place that turns the run-time
// link count into ChainModel's template argument.
template <class F>
decltype(auto) WithLinks(const ChainParams& chain, F&& f) {
  switch (chain.links) {
    case 2: return f(std::integral_constant<int, 2>{});
    case 3: return f(std::integral_constant<int, 3>{});
    case 4: return f(std::integral_constant<int, 4>{});
    case 5: return f(std::integral_constant<int, 5>{});
    case 6: return f(std::integral_constant<int, 6>{});
  }
  static_assert(kMaxLinks == 6, "extend WithLinks");
  throw std::invalid_argument("collocation: chain: links must be in 2.." + std::to_string(kMaxLinks) + ", got " +
                              std::to_string(chain.links));
}

}  // namespace

Dynamics PendubotDynamics(const PendubotModel& model) { return MakeDynamics(4, 1, PendubotRhs{model}); }

Dynamics ChainDynamics(const ChainParams& chain) {
  return WithLinks(chain, [&](auto links) {
    constexpr int N = decltype(links)::value;
    ChainRhs<N> rhs{ChainModel<N>(chain)};
    for (int joint : chain.active()) rhs.active[rhs.controls++] = joint - 1;
    if (rhs.controls < 1 || rhs.controls > kMaxCollocationControls)
      throw std::invalid_argument("collocation: chain: needs 1.." + std::to_string(kMaxCollocationControls) +
                                  " active joints, got " + std::to_string(rhs.controls));
    return MakeDynamics(2 * N, rhs.controls, rhs);
  });
}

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

void CollocationSpec::Validate(int states, int controls) const {
  auto fail = [](const std::string& field, const std::string& what) {
    throw std::invalid_argument("collocation: " + field + ": " + what);
  };
  if (states < 1 || states > kMaxCollocationStates)
    fail("states", "must be in 1.." + std::to_string(kMaxCollocationStates) + ", got " + std::to_string(states));
  if (controls < 1 || controls > kMaxCollocationControls)
    fail("controls", "must be in 1.." + std::to_string(kMaxCollocationControls) + ", got " + std::to_string(controls));
  if (intervals < 2 || intervals > 100000) fail("intervals", "must be in 2..100000, got " + std::to_string(intervals));
  if (!(std::isfinite(tf_s) && tf_s > 0)) fail("tf_s", "must be a finite time > 0 s, got " + Text(tf_s));
  if (objective == CollocationObjective::kTime) {
    if (!(std::isfinite(tf_min_s) && tf_min_s > 0 && std::isfinite(tf_max_s) && tf_min_s < tf_max_s))
      fail("tf_min_s, tf_max_s",
           "must satisfy 0 < tf_min_s < tf_max_s, finite; got " + Text(tf_min_s) + ", " + Text(tf_max_s));
    if (!std::isfinite(umax_nm)) fail("umax_nm", "the time objective needs a finite torque bound");
  }
  if (!(umax_nm > 0)) fail("umax_nm", "must be > 0 N m (infinity: unbounded), got " + Text(umax_nm));
  if (!(std::isfinite(effort_weight) && effort_weight >= 0))
    fail("effort_weight", "must be a finite number >= 0, got " + Text(effort_weight));
  if (effort_weight > 0 && objective != CollocationObjective::kTime)
    fail("effort_weight",
         "regularises the time objective only, got " + Text(effort_weight) + " for " + ToString(objective));
  if (static_cast<int>(start.size()) != states || static_cast<int>(target.size()) != states)
    fail("start, target", "need " + std::to_string(states) + " components each");
  for (size_t i = 0; i < start.size(); ++i)
    if (!std::isfinite(start[i]) || !std::isfinite(target[i])) fail("start, target", "must be finite");
}

HermiteSimpson::HermiteSimpson(Dynamics dynamics, CollocationSpec spec)
    : dyn_(std::move(dynamics)), spec_(std::move(spec)), n_(dyn_.states), m_(dyn_.controls) {
  spec_.Validate(n_, m_);
  if (!dyn_.f || !dyn_.f_jet || !dyn_.f_jet_narrow || !dyn_.f_jet_medium)
    throw std::invalid_argument("collocation: dynamics: the double and every Jet function are needed");
  const int m = local_variables();
  jet_width_ = m <= kNarrowJet ? kNarrowJet : m <= kMediumJet ? kMediumJet : kIntervalVariables;
}

void HermiteSimpson::VariableBounds(double* lower, double* upper) const {
  const int nv = num_variables(), big_n = spec_.intervals;
  std::fill(lower, lower + nv, -kNoBound);
  std::fill(upper, upper + nv, kNoBound);
  const double umax = std::isfinite(spec_.umax_nm) ? spec_.umax_nm : kNoBound;
  for (int k = 0; k <= big_n; ++k)
    for (int j = 0; j < m_; ++j) {
      lower[torque_index(k, j)] = -umax;
      upper[torque_index(k, j)] = umax;
      if (k < big_n) {
        lower[midpoint_torque_index(k, j)] = -umax;
        upper[midpoint_torque_index(k, j)] = umax;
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
// basis at 0, 1/2, 1), summed over the controls.
double HermiteSimpson::Effort(const double* z) const {
  const double h = tf(z) / spec_.intervals;
  double sum = 0;
  for (int k = 0; k < spec_.intervals; ++k)
    for (int j = 0; j < m_; ++j) {
      const double u0 = z[torque_index(k, j)], uc = z[midpoint_torque_index(k, j)], u1 = z[torque_index(k + 1, j)];
      sum += 2 * u0 * u0 + 8 * uc * uc + 2 * u1 * u1 + 2 * u0 * uc + 2 * uc * u1 - u0 * u1;
    }
  return h / 15.0 * sum;
}

double HermiteSimpson::Objective(const double* z) const {
  switch (spec_.objective) {
    case CollocationObjective::kFeasible: return 0.0;
    case CollocationObjective::kTime:
      return spec_.effort_weight > 0 ? tf(z) + TimeRegularisationFactor() * Effort(z) : tf(z);
    case CollocationObjective::kEffort: return Effort(z);
  }
  return 0.0;
}

double HermiteSimpson::TimeRegularisationFactor() const {
  return spec_.objective == CollocationObjective::kTime ? spec_.effort_weight / (spec_.umax_nm * spec_.umax_nm) : 0.0;
}

void HermiteSimpson::ObjectiveGradient(const double* z, double* grad) const {
  std::fill(grad, grad + num_variables(), 0.0);
  if (spec_.objective == CollocationObjective::kFeasible) return;
  // The effort's gradient, times `factor` (1 for effort; the regularisation's for time, where the
  // effort also grows with tf: d/dtf = effort / tf).
  double factor = 1.0;
  if (spec_.objective == CollocationObjective::kTime) {
    grad[tf_index()] = 1.0;
    factor = TimeRegularisationFactor();
    if (factor == 0.0) return;
    grad[tf_index()] += factor * Effort(z) / tf(z);
  }
  const double s = factor * tf(z) / spec_.intervals / 15.0;
  for (int k = 0; k < spec_.intervals; ++k)
    for (int j = 0; j < m_; ++j) {
      const double u0 = z[torque_index(k, j)], uc = z[midpoint_torque_index(k, j)], u1 = z[torque_index(k + 1, j)];
      grad[torque_index(k, j)] += s * (4 * u0 + 2 * uc - u1);
      grad[midpoint_torque_index(k, j)] += s * (16 * uc + 2 * u0 + 2 * u1);
      grad[torque_index(k + 1, j)] += s * (4 * u1 + 2 * uc - u0);
    }
}

template <typename T>
void HermiteSimpson::IntervalDefect(const T* xk, const T* xk1, const T* uk, const T* uc, const T* uk1, const T& h,
                                    T* d) const {
  T fk[kMaxCollocationStates], fk1[kMaxCollocationStates], xc[kMaxCollocationStates], fc[kMaxCollocationStates];
  auto rhs = [this](const T* x, const T* u, T* dx) {
    if constexpr (std::is_same_v<T, double>)
      dyn_.f(x, u, dx);
    else if constexpr (std::is_same_v<T, ceres::Jet<double, kNarrowJet>>)
      dyn_.f_jet_narrow(x, u, dx);
    else if constexpr (std::is_same_v<T, ceres::Jet<double, kMediumJet>>)
      dyn_.f_jet_medium(x, u, dx);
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
    IntervalDefect<double>(z + state_index(k), z + state_index(k + 1), z + torque_index(k),
                           z + midpoint_torque_index(k), z + torque_index(k + 1), h, c + n_ * k);
    for (int i = 0; i < n_; ++i) finite = finite && std::isfinite(c[n_ * k + i]);
  }
  return finite;
}

// Each interval's n rows are dense over its local variables, in the order x_k, x_{k+1}, u_k,
// u_{k+1/2}, u_{k+1}, tf (the Jet's components).
int HermiteSimpson::local_variables() const { return 2 * n_ + 3 * m_ + (free_tf() ? 1 : 0); }

void HermiteSimpson::LocalVariables(const double* z, int k, double* w, int* global) const {
  int j = 0;
  for (int i = 0; i < n_; ++i) global[j++] = state_index(k) + i;
  for (int i = 0; i < n_; ++i) global[j++] = state_index(k + 1) + i;
  for (int i = 0; i < m_; ++i) global[j++] = torque_index(k, i);
  for (int i = 0; i < m_; ++i) global[j++] = midpoint_torque_index(k, i);
  for (int i = 0; i < m_; ++i) global[j++] = torque_index(k + 1, i);
  if (free_tf()) global[j++] = tf_index();
  if (w != nullptr)
    for (int i = 0; i < j; ++i) w[i] = z[global[i]];
}

template <int W>
void HermiteSimpson::LocalJetDefects(const double* w, ceres::Jet<double, W>* d) const {
  using J = ceres::Jet<double, W>;
  J xk[kMaxCollocationStates], xk1[kMaxCollocationStates];
  for (int i = 0; i < n_; ++i) {
    xk[i] = J(w[i], i);
    xk1[i] = J(w[n_ + i], n_ + i);
  }
  J u[3 * kMaxCollocationControls];  // u_k, u_{k+1/2}, u_{k+1}
  for (int i = 0; i < 3 * m_; ++i) u[i] = J(w[2 * n_ + i], 2 * n_ + i);
  const int tf_local = 2 * n_ + 3 * m_;
  const J h = free_tf() ? J(w[tf_local], tf_local) / double(spec_.intervals) : J(spec_.tf_s / spec_.intervals);
  IntervalDefect<J>(xk, xk1, u, u + m_, u + 2 * m_, h, d);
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
  switch (jet_width_) {
    case kNarrowJet: return DefectJacobianWith<kNarrowJet>(z, values);
    case kMediumJet: return DefectJacobianWith<kMediumJet>(z, values);
    default: return DefectJacobianWith<kIntervalVariables>(z, values);
  }
}

template <int W>
bool HermiteSimpson::DefectJacobianWith(const double* z, double* values) const {
  const int m = local_variables();
  double w[kIntervalVariables];
  int global[kIntervalVariables];
  ceres::Jet<double, W> d[kMaxCollocationStates];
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
  switch (jet_width_) {
    case kNarrowJet: return LagrangianHessianWith<kNarrowJet>(z, objective_factor, multipliers, values);
    case kMediumJet: return LagrangianHessianWith<kMediumJet>(z, objective_factor, multipliers, values);
    default: return LagrangianHessianWith<kIntervalVariables>(z, objective_factor, multipliers, values);
  }
}

template <int W>
bool HermiteSimpson::LagrangianHessianWith(const double* z, double objective_factor, const double* multipliers,
                                           double* values) const {
  const int m = local_variables();
  double w[kIntervalVariables], wp[kIntervalVariables];
  int global[kIntervalVariables];
  double hess[kIntervalVariables][kIntervalVariables];
  ceres::Jet<double, W> d[kMaxCollocationStates];
  // The gradient of lambda . d over the local variables, exact by Jets, at wp.
  auto gradient = [&](const double* lambda, double* g) {
    LocalJetDefects(wp, d);
    for (int j = 0; j < m; ++j) {
      g[j] = 0;
      for (int i = 0; i < n_; ++i) g[j] += lambda[i] * d[i].v[j];
    }
  };
  // The effort's weight: 1 for effort, the regularisation's for time (0 without one).
  const double weight = spec_.objective == CollocationObjective::kEffort ? 1.0 : TimeRegularisationFactor();
  const int tf_local = 2 * n_ + 3 * m_;  // tf's local position when it is free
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
    // The effort's quadratic form h/15 (2 u0^2 + 8 uc^2 + 2 u1^2 + 2 u0 uc + 2 uc u1 - u0 u1), per
    // control j on its local positions u0 = 2n + j, uc = 2n + m + j, u1 = 2n + 2m + j; with tf free
    // (the time objective's regularisation) h = tf / N also couples tf with each torque.
    const double q[3][3] = {{4, 2, -1}, {2, 16, 2}, {-1, 2, 4}};
    const double tf_k = free_tf() ? w[tf_local] : spec_.tf_s;
    const double effort_scale = objective_factor * weight * tf_k / spec_.intervals / 15.0;
    const double cross_scale = objective_factor * weight / spec_.intervals / 15.0;  // d/dtf of effort_scale
    for (int a = 0; a < m; ++a)
      for (int b = 0; b <= a; ++b) {
        double v = 0.5 * (hess[a][b] + hess[b][a]);
        const int ra = a - 2 * n_, rb = b - 2 * n_;  // offsets into the controls' block
        if (weight != 0.0 && ra >= 0 && rb >= 0 && ra < 3 * m_ && rb < 3 * m_ && ra % m_ == rb % m_)
          v += effort_scale * q[ra / m_][rb / m_];
        if (weight != 0.0 && free_tf() && a == tf_local && rb >= 0 && rb < 3 * m_) {
          const int j = rb % m_, row = rb / m_;  // d^2 effort / dtf du_b: the form's row times (u0, uc, u1)
          for (int col = 0; col < 3; ++col) v += cross_scale * q[row][col] * w[2 * n_ + col * m_ + j];
        }
        values[e++] = v;
        finite = finite && std::isfinite(v);
      }
  }
  return finite;
}

double HermiteSimpson::Torque(const double* z, double t, int j) const {
  const double t_end = tf(z);
  if (!(t >= 0.0 && t < t_end)) return 0.0;
  const double h = t_end / spec_.intervals;
  const int k = std::min(static_cast<int>(t / h), spec_.intervals - 1);
  const double s = t / h - k;  // in [0, 1]
  const double u0 = z[torque_index(k, j)], uc = z[midpoint_torque_index(k, j)], u1 = z[torque_index(k + 1, j)];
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
  dyn_.f(xk, z + torque_index(k), fk);
  dyn_.f(xk1, z + torque_index(k + 1), fk1);
  const double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
  const double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
  for (int i = 0; i < n_; ++i) x[i] = h00 * xk[i] + h10 * h * fk[i] + h01 * xk1[i] + h11 * h * fk1[i];
}

std::vector<double> HermiteSimpson::Pack(const std::function<void(double, double*)>& state,
                                         const std::function<void(double, double*)>& controls, double tf_s) const {
  std::vector<double> z(num_variables(), 0.0);
  const double h = tf_s / spec_.intervals;
  for (int k = 0; k <= spec_.intervals; ++k) {
    state(k * h, z.data() + state_index(k));
    controls(k * h, z.data() + torque_index(k));
    if (k < spec_.intervals) controls((k + 0.5) * h, z.data() + midpoint_torque_index(k));
  }
  if (free_tf()) z[tf_index()] = tf_s;
  return z;
}

std::vector<double> HermiteSimpson::Pack(const std::function<void(double, double*)>& state,
                                         const std::function<double(double)>& torque, double tf_s) const {
  if (m_ != 1)
    throw std::invalid_argument("collocation: Pack with one torque function needs one control, the dynamics have " +
                                std::to_string(m_));
  return Pack(state, std::function<void(double, double*)>([&](double t, double* u) { u[0] = torque(t); }), tf_s);
}

std::vector<double> HermiteSimpson::KnotTimes(const double* z) const {
  std::vector<double> t(spec_.intervals + 1);
  for (int k = 0; k <= spec_.intervals; ++k) t[k] = tf(z) * k / spec_.intervals;
  return t;
}

double HermiteSimpson::PeakTorque(const double* z) const {
  double peak = 0;
  for (int k = 0; k <= spec_.intervals; ++k)
    for (int j = 0; j < m_; ++j) {
      peak = std::max(peak, std::abs(z[torque_index(k, j)]));
      if (k < spec_.intervals) peak = std::max(peak, std::abs(z[midpoint_torque_index(k, j)]));
    }
  return peak;
}

// Knots and midpoints in time order: u_0, u_{1/2}, u_1, ..., u_N.
double HermiteSimpson::NodeVariation(const double* z, int j) const {
  double sum = 0;
  for (int k = 0; k < spec_.intervals; ++k) {
    const double u0 = z[torque_index(k, j)], uc = z[midpoint_torque_index(k, j)], u1 = z[torque_index(k + 1, j)];
    sum += std::abs(uc - u0) + std::abs(u1 - uc);
  }
  return sum;
}

int HermiteSimpson::NodeReversals(const double* z, int j, double min_step_nm) const {
  std::vector<double> u;
  for (int k = 0; k < spec_.intervals; ++k) {
    u.push_back(z[torque_index(k, j)]);
    u.push_back(z[midpoint_torque_index(k, j)]);
  }
  u.push_back(z[torque_index(spec_.intervals, j)]);
  int reversals = 0;
  for (size_t i = 1; i + 1 < u.size(); ++i) {
    const double before = u[i] - u[i - 1], after = u[i + 1] - u[i];
    if (before * after < 0 && std::abs(before) > min_step_nm && std::abs(after) > min_step_nm) ++reversals;
  }
  return reversals;
}

int HermiteSimpson::NodeSignChanges(const double* z, int j) const {
  int changes = 0;
  double last = 0;  // the last nonzero node
  auto visit = [&](double u) {
    if (u == 0) return;
    if (last != 0 && (u > 0) != (last > 0)) ++changes;
    last = u;
  };
  for (int k = 0; k < spec_.intervals; ++k) {
    visit(z[torque_index(k, j)]);
    visit(z[midpoint_torque_index(k, j)]);
  }
  visit(z[torque_index(spec_.intervals, j)]);
  return changes;
}

HermiteSimpson ChainTranscription(const ChainParams& chain, CollocationSpec spec) {
  return HermiteSimpson(ChainDynamics(chain), std::move(spec));
}

std::vector<double> ChainStraightLineGuess(const ChainParams& chain, const HermiteSimpson& t, double tf_s) {
  return WithLinks(chain, [&](auto links) {
    constexpr int N = decltype(links)::value;
    const ChainModel<N> model(chain);
    const std::vector<int> active = chain.active();
    const std::vector<double>& start = t.spec().start;
    const std::vector<double>& target = t.spec().target;
    // s = 3 tau^2 - 2 tau^3 starts and ends at rest; the start's own velocity is left to the solver.
    auto path = [&](double time, ChainState<double, N>* x, std::array<double, N>* ddq) {
      const double tau = time / tf_s;
      const double s = tau * tau * (3 - 2 * tau), ds = 6 * tau * (1 - tau) / tf_s, dds = (6 - 12 * tau) / (tf_s * tf_s);
      for (int j = 0; j < N; ++j) {
        const double d = target[j] - start[j];
        x->q[j] = start[j] + d * s;
        x->dq[j] = d * ds;
        (*ddq)[j] = d * dds;
      }
    };
    auto state = [&](double time, double* out) {
      ChainState<double, N> x;
      std::array<double, N> ddq;
      path(time, &x, &ddq);
      for (int j = 0; j < N; ++j) out[j] = x.q[j], out[N + j] = x.dq[j];
    };
    auto controls = [&](double time, double* u) {  // the active rows of M(q) q'' + H(q, q')
      ChainState<double, N> x;
      std::array<double, N> ddq;
      path(time, &x, &ddq);
      const auto m = model.Inertia(x.q);
      const auto h = model.Coriolis(x);
      for (size_t a = 0; a < active.size(); ++a) {
        const int j = active[a] - 1;
        u[a] = h[j];
        for (int l = 0; l < N; ++l) u[a] += m[j][l] * ddq[l];
      }
    };
    return t.Pack(state, controls, tf_s);
  });
}

std::vector<double> ChainFourierGuess(const ChainParams& chain, const HermiteSimpson& t,
                                      const JointHarmonics<double>& h, double tf_s) {
  const int n = chain.links;
  if (h.joints != t.controls() || h.joints < 1)
    throw std::invalid_argument("Fourier guess: " + std::to_string(h.joints) + " series for " +
                                std::to_string(t.controls()) + " controls");
  const double own_tf = 2 * M_PI / h.joint[0].w;
  const double dt = own_tf / (2 * t.intervals());  // knots and midpoints
  const ChainReferenceRun run = SimulateChainReference(chain, h, t.spec().start, 0.0, dt, ReferenceOptions{});
  if (!run.ok) throw std::runtime_error("Fourier guess: the reference run failed: " + run.message);
  // No gravity: q(t) = q_F(sigma t) solves M q'' + H = tau under sigma^2 tau_F(sigma t), so the
  // stretched Fourier trajectory is an exact solution for the new tf too.
  const double stretch = own_tf / tf_s;
  auto state = [&](double time, double* x) {  // the nearest sample (the grids coincide up to rounding)
    const double own = time * stretch;
    const size_t j = std::min(run.samples.size() - 1, static_cast<size_t>(std::llround(own / dt)));
    const Sample& s = run.samples[j];
    for (int i = 0; i < n; ++i) x[i] = s.q[i], x[n + i] = s.dq[i] * stretch;
  };
  auto controls = [&](double time, double* u) {
    const double own = std::min(time * stretch, std::nextafter(own_tf, 0.0));
    for (int a = 0; a < h.joints; ++a) u[a] = FourierTorque(h.joint[a], own) * stretch * stretch;
  };
  return t.Pack(state, controls, tf_s);
}

std::vector<double> JointTorques(const ChainParams& chain, const HermiteSimpson& t, const double* z, double time) {
  std::vector<double> tau(chain.links, 0.0);
  const std::vector<int> active = chain.active();
  for (size_t a = 0; a < active.size(); ++a) tau[active[a] - 1] = t.Torque(z, time, static_cast<int>(a));
  return tau;
}

namespace {

// One reference run's terminal report (eq. 19 generalised), the effort and peak left to the caller.
TerminalReport ChainReport(const ChainParams& chain, const HermiteSimpson& t, const ChainReferenceRun& run,
                           std::span<const double> beta, double tf_s) {
  const int n = chain.links;
  TerminalReport r;
  r.integrator = "cvodes";
  r.tf_s = tf_s;
  r.ok = run.ok;
  r.message = run.message;
  if (!run.ok) {
    r.ft = Problem::kFailureFitness;
    return r;
  }
  r.q.assign(run.at_tf.begin(), run.at_tf.begin() + n);
  r.dq.assign(run.at_tf.begin() + n, run.at_tf.end());
  r.err_q.resize(n);
  for (int j = 0; j < n; ++j) r.err_q[j] = r.q[j] - t.spec().target[j];
  r.energy = WithLinks(chain, [&](auto links) {
    constexpr int N = decltype(links)::value;
    ChainState<double, N> x;
    for (int j = 0; j < N; ++j) x.q[j] = r.q[j], x.dq[j] = r.dq[j];
    return ChainModel<N>(chain).KineticEnergy(x);
  });
  r.ft = r.energy;
  for (int j = 0; j < n; ++j) r.ft += beta[j] * r.err_q[j] * r.err_q[j];
  if (!std::isfinite(r.ft)) {
    r.ok = false;
    r.message = "non-finite terminal state";
    r.ft = Problem::kFailureFitness;
  }
  return r;
}

}  // namespace

CollocationCheck VerifyChainCollocation(const ChainParams& chain, const HermiteSimpson& t, const std::vector<double>& z,
                                        std::span<const double> beta, double sample_dt,
                                        const ReferenceOptions& options) {
  if (t.states() != 2 * chain.links || static_cast<int>(chain.active().size()) != t.controls())
    throw std::invalid_argument("collocation check: the transcription is not this chain's");
  if (static_cast<int>(beta.size()) != chain.links)
    throw std::invalid_argument("collocation check: beta needs one entry per joint");
  const double tf_s = t.tf(z.data());
  std::vector<std::function<double(double)>> torques;
  for (int a = 0; a < t.controls(); ++a) torques.push_back([&, a](double time) { return t.Torque(z.data(), time, a); });
  const std::vector<double> knots = t.KnotTimes(z.data());
  const std::vector<double>& x0 = t.spec().start;
  const ChainReferenceRun run = SimulateChainReferenceTorque(chain, torques, tf_s, knots, x0, 0.0, sample_dt, options);
  CollocationCheck check;
  check.report = ChainReport(chain, t, run, beta, tf_s);
  TerminalReport& r = check.report;
  // The check figure: Adams-Moulton at the same tolerances (the free-control checks keep BDF and
  // Adams-Moulton, the pair before VerificationPair; see docs/architecture.md).
  ReferenceOptions adams = options;
  adams.method = ReferenceMethod::kAdams;
  const ChainReferenceRun second = SimulateChainReferenceTorque(chain, torques, tf_s, knots, x0, 0.0, 0.0, adams);
  r.ft_check = ChainReport(chain, t, second, beta, tf_s).ft;
  if (!r.ok) return check;
  // The interpolant's own effort (exact) and peak (on a fine grid: a quadratic can bulge between
  // its nodes).
  r.effort = t.Effort(z.data());
  const int fine = 16 * t.intervals();
  for (int k = 0; k < fine; ++k)
    for (int a = 0; a < t.controls(); ++a)
      r.peak_torque_nm = std::max(r.peak_torque_nm, std::abs(torques[a](tf_s * k / fine)));
  check.samples = run.samples;
  return check;
}

void CollocationPolishOptions::Validate() const {
  auto require = [](bool ok, const char* name, const std::string& what) {
    if (!ok) throw std::invalid_argument(std::string("collocation polish: ") + name + ": " + what);
  };
  require(max_steps >= 0 && max_steps <= 100, "max_steps", "must be in 0..100");
  require(modes >= 0 && modes <= 64, "modes", "must be in 0..64 (0: 2 n + 2)");
  require(std::isfinite(target_ft) && target_ft > 0, "target_ft", "must be a finite number > 0");
  require(std::isfinite(saturation_band) && saturation_band > 0 && saturation_band <= 1, "saturation_band",
          "must lie in (0, 1]");
}

CollocationPolish PolishChainCollocation(const ChainParams& chain, const HermiteSimpson& t,
                                         const std::vector<double>& z, std::span<const double> beta,
                                         const CollocationPolishOptions& options) {
  options.Validate();
  if (t.states() != 2 * chain.links || static_cast<int>(chain.active().size()) != t.controls())
    throw std::invalid_argument("collocation polish: the transcription is not this chain's");
  if (static_cast<int>(beta.size()) != chain.links)
    throw std::invalid_argument("collocation polish: beta needs one entry per joint");
  if (static_cast<int>(z.size()) != t.num_variables())
    throw std::invalid_argument("collocation polish: z has " + std::to_string(z.size()) +
                                " values, the transcription " + std::to_string(t.num_variables()));
  const int n = t.states(), m = t.controls(), big_n = t.intervals();
  const int modes = options.modes > 0 ? options.modes : n + 2;  // n states: 2 links + 2
  const bool free_tf = t.free_tf();
  const int columns = modes * m + (free_tf ? 1 : 0);
  const double umax = t.spec().umax_nm;
  const double tf0 = t.tf(z.data());
  const double scale_u = std::max(1.0, t.PeakTorque(z.data()));

  // The nodes in time order (knot k: 2k, midpoint k: 2k + 1) with their index in z, their time in
  // units of tf and the weight of the correction there.
  struct Node {
    int index;
    double s, weight;
  };
  std::vector<Node> nodes;
  for (int k = 0; k <= big_n; ++k)
    for (int half = 0; half < (k < big_n ? 2 : 1); ++half)
      for (int j = 0; j < m; ++j) {
        const int index = half ? t.midpoint_torque_index(k, j) : t.torque_index(k, j);
        const double margin = std::isfinite(umax) ? (umax - std::abs(z[index])) / (options.saturation_band * umax) : 1;
        nodes.push_back({index, (k + 0.5 * half) / big_n, std::clamp(margin, 0.0, 1.0)});
      }
  // z moved by the coefficients c (torque modes per control in units of scale_u, then tf relative).
  auto moved = [&](const Eigen::VectorXd& c) {
    std::vector<double> out = z;
    for (size_t e = 0; e < nodes.size(); ++e) {
      const Node& node = nodes[e];
      const int j = static_cast<int>(e % m);
      double du = 0;
      for (int i = 0; i < modes; ++i) du += c[j * modes + i] * std::sin((i + 1) * M_PI * node.s);
      out[node.index] = z[node.index] + node.weight * scale_u * du;
      if (std::isfinite(umax)) out[node.index] = std::clamp(out[node.index], -umax, umax);
    }
    if (free_tf) out[t.tf_index()] = tf0 * (1 + c[columns - 1]);
    return out;
  };
  CollocationPolish result;
  const std::vector<double>& target = t.spec().target;
  // The BDF run's terminal residual and ft; false when the run fails.
  auto evaluate = [&](const std::vector<double>& x, Eigen::VectorXd* r, double* ft) {
    std::vector<std::function<double(double)>> torques;
    for (int a = 0; a < m; ++a) torques.push_back([&, a](double time) { return t.Torque(x.data(), time, a); });
    const double tf_s = t.tf(x.data());
    const ChainReferenceRun run = SimulateChainReferenceTorque(chain, torques, tf_s, t.KnotTimes(x.data()),
                                                               t.spec().start, 0.0, 0.0, options.reference);
    ++result.reference_runs;
    if (!run.ok) return false;
    r->resize(n);
    for (int i = 0; i < n; ++i) (*r)[i] = run.at_tf[i] - target[i];
    *ft = ChainReport(chain, t, run, beta, tf_s).ft;
    return std::isfinite(*ft) && r->allFinite();
  };

  Eigen::VectorXd c = Eigen::VectorXd::Zero(columns), r;
  double ft = 0;
  result.z = z;
  if (!evaluate(z, &r, &ft)) {
    result.ft_before = result.ft_after = Problem::kFailureFitness;
    result.stopped = "reference_failed";
    return result;
  }
  result.ft_before = ft;
  result.stopped = "max_steps";
  for (int step = 0; step < options.max_steps; ++step) {
    if (ft <= options.target_ft) {
      result.stopped = "target";
      break;
    }
    Eigen::MatrixXd jac(n, columns);
    const double delta = 1e-6;  // in units of scale_u (torque) and of tf (relative)
    bool ok = true;
    for (int col = 0; col < columns && ok; ++col) {
      Eigen::VectorXd cp = c, rp;
      cp[col] += delta;
      double ftp = 0;
      ok = evaluate(moved(cp), &rp, &ftp);
      if (ok) jac.col(col) = (rp - r) / delta;
    }
    if (!ok) {
      result.stopped = "reference_failed";
      break;
    }
    const Eigen::VectorXd dc = jac.completeOrthogonalDecomposition().solve(-r);  // least norm
    bool accepted = false;
    for (double fraction = 1.0; fraction >= 0.125 && !accepted; fraction *= 0.5) {
      const Eigen::VectorXd trial = c + fraction * dc;
      Eigen::VectorXd rt;
      double ftt = 0;
      if (evaluate(moved(trial), &rt, &ftt) && ftt < ft) {
        c = trial;
        r = rt;
        ft = ftt;
        accepted = true;
      }
    }
    if (!accepted) {
      result.stopped = "no_progress";
      break;
    }
    ++result.steps;
  }
  if (result.stopped == "max_steps" && ft <= options.target_ft) result.stopped = "target";
  result.z = moved(c);
  result.ft_after = ft;
  for (const Node& node : nodes)
    result.max_change_nm = std::max(result.max_change_nm, std::abs(result.z[node.index] - z[node.index]));
  result.tf_change_s = t.tf(result.z.data()) - tf0;
  return result;
}

}  // namespace pendubench
