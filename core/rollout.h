// The fast fixed-step integrator: classical RK4 over exactly one period [0, tf], tf = 2 pi / w,
// templated on the scalar so the same code gives values (double) and derivatives (ceres::Jet).
//
// Why it is fast: with N equal steps, the RK4 stage times are t = k tf / (2N), k = 0..2N, so the
// harmonic phases w t = pi k / N do not depend on w. TimeGrid tabulates sin(i pi k / N) and
// cos(i pi k / N) once per (N, D); a rollout then needs no trigonometry for the torque at all:
//   u_k = sum_i A_i sin(i pi k / N + phi_i) = sum_i (A_i cos phi_i) S_ki + (A_i sin phi_i) C_ki.
// w enters only through the step length h = tf / N.
#pragma once

#include <cmath>
#include <vector>

#include "core/fourier.h"
#include "core/model.h"

namespace pendubench {

class TimeGrid {
 public:
  TimeGrid(int steps, int harmonics);
  int steps() const { return steps_; }
  int harmonics() const { return d_; }
  // Row k (k = 0..2N) holds sin(i pi k / N) for i = 1..D, then cos(i pi k / N) for i = 1..D.
  const double* row(int k) const { return table_.data() + static_cast<size_t>(k) * 2 * d_; }

 private:
  int steps_, d_;
  std::vector<double> table_;
};

namespace rollout_detail {
template <typename T>
inline State<T> Axpy(const State<T>& x, const T& a, const State<T>& k) {
  return {x.q1 + a * k.q1, x.q2 + a * k.q2, x.dq1 + a * k.dq1, x.dq2 + a * k.dq2};
}
}  // namespace rollout_detail

// Integrates the undisturbed model under the open-loop torque of eq. 17 from x0 over [0, tf] with
// grid.steps() RK4 steps and returns x(tf). visit(step, t, x, u) is called after every step
// (pass a no-op lambda on the hot path; it inlines away). grid.harmonics() must equal h.d.
template <typename T, typename Visit>
State<T> RolloutRK4(const PendubotModel& model, const TimeGrid& grid, const Harmonics<T>& h,
                    const State<double>& x0, Visit&& visit) {
  using std::cos;
  using std::sin;
  const int d = h.d, n = grid.steps();
  T s[kMaxHarmonics], c[kMaxHarmonics];  // u = sum_i s_i sin(i th) + c_i cos(i th)
  for (int i = 0; i < d; ++i) {
    s[i] = h.a[i] * cos(h.phi[i]);
    c[i] = h.a[i] * sin(h.phi[i]);
  }
  auto torque = [&](int k) {
    const double* r = grid.row(k);
    T u = s[0] * r[0] + c[0] * r[d];
    for (int i = 1; i < d; ++i) u += s[i] * r[i] + c[i] * r[d + i];
    return u;
  };
  auto f = [&](const State<T>& x, const T& u) {
    return model.DerivativeSC(x, u, T(cos(x.q2)), T(sin(x.q2)));
  };
  const T dt = (2.0 * M_PI / n) / h.w;
  const T half = 0.5 * dt, sixth = dt / 6.0;
  State<T> x{T(x0.q1), T(x0.q2), T(x0.dq1), T(x0.dq2)};
  T u0 = torque(0);
  for (int j = 0; j < n; ++j) {
    const T um = torque(2 * j + 1), u1 = torque(2 * j + 2);
    const State<T> k1 = f(x, u0);
    const State<T> k2 = f(rollout_detail::Axpy(x, half, k1), um);
    const State<T> k3 = f(rollout_detail::Axpy(x, half, k2), um);
    const State<T> k4 = f(rollout_detail::Axpy(x, dt, k3), u1);
    x.q1 += sixth * (k1.q1 + 2.0 * (k2.q1 + k3.q1) + k4.q1);
    x.q2 += sixth * (k1.q2 + 2.0 * (k2.q2 + k3.q2) + k4.q2);
    x.dq1 += sixth * (k1.dq1 + 2.0 * (k2.dq1 + k3.dq1) + k4.dq1);
    x.dq2 += sixth * (k1.dq2 + 2.0 * (k2.dq2 + k3.dq2) + k4.dq2);
    visit(j + 1, dt * double(j + 1), x, u1);
    u0 = u1;
  }
  return x;
}

template <typename T>
State<T> RolloutRK4(const PendubotModel& model, const TimeGrid& grid, const Harmonics<T>& h,
                    const State<double>& x0) {
  return RolloutRK4(model, grid, h, x0, [](int, const T&, const State<T>&, const T&) {});
}

}  // namespace pendubench
