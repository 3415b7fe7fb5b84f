// The fast fixed-step integrators: explicit Runge-Kutta schemes over exactly one period [0, tf],
// tf = 2 pi / w, templated on the scalar so the same code gives values (double) and derivatives
// (ceres::Jet) and SIMD lanes. One templated rollout, ChainRolloutSteps<Scheme>, serves every scheme
// and every chain size (the Pendubot is N = 2); a scheme is only its
// Butcher tableau (nodes c, matrix a, weights b), so the loops over stages unroll at compile time
// and zero tableau entries cost nothing.
//
// Why it is fast: with N equal steps, a stage of step j sits at t = (j + c_s) tf / N, so the
// harmonic phases w t = 2 pi (j + c_s) / N do not depend on w. TimeGrid tabulates
// sin(i 2 pi (j + c) / N) and cos(...) once per (scheme, N, D); a rollout then needs no
// trigonometry for the torque at all:
//   u = sum_i A_i sin(i phase + phi_i) = sum_i (A_i cos phi_i) S_i + (A_i sin phi_i) C_i.
// w enters only through the step length h = tf / N. The only trigonometry left is one sincos per
// relative angle q_2..q_n per step, carried to the stages by SinCosNear (for the Pendubot: one of q2).
#pragma once

#include <array>
#include <cmath>
#include <span>
#include <stdexcept>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <ceres/jet_fwd.h>

#include "core/fourier.h"
#include "core/model.h"

#if defined(__GNUC__)
#define PENDUBENCH_ALWAYS_INLINE __attribute__((always_inline))
#define PENDUBENCH_FLATTEN __attribute__((flatten))
#else
#define PENDUBENCH_FLATTEN
#define PENDUBENCH_ALWAYS_INLINE
#endif

namespace pendubench {

// Classical 4th-order Runge-Kutta (4 stages).
struct Rk4Scheme {
  static constexpr const char* kName = "rk4";
  static constexpr int kOrder = 4;
  static constexpr int kStages = 4;
  static constexpr std::array<double, 4> c{0.0, 0.5, 0.5, 1.0};
  static constexpr std::array<std::array<double, 4>, 4> a{{
      {0, 0, 0, 0},
      {0.5, 0, 0, 0},
      {0, 0.5, 0, 0},
      {0, 0, 1.0, 0},
  }};
  static constexpr std::array<double, 4> b{1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6};
};

// A classical 6th-order, 7-stage explicit Runge-Kutta with rational coefficients.
struct Rk6Scheme {
  static constexpr const char* kName = "rk6";
  static constexpr int kOrder = 6;
  static constexpr int kStages = 7;
  static constexpr std::array<double, 7> c{0.0, 1.0 / 3, 2.0 / 3, 1.0 / 3, 0.5, 0.5, 1.0};
  static constexpr std::array<std::array<double, 7>, 7> a{{
      {},
      {1.0 / 3},
      {0, 2.0 / 3},
      {1.0 / 12, 1.0 / 3, -1.0 / 12},
      {-1.0 / 16, 9.0 / 8, -3.0 / 16, -3.0 / 8},
      {0, 9.0 / 8, -3.0 / 8, -3.0 / 4, 0.5},
      {9.0 / 44, -9.0 / 11, 63.0 / 44, 18.0 / 11, 0, -16.0 / 11},
  }};
  static constexpr std::array<double, 7> b{11.0 / 120, 0, 27.0 / 40, 27.0 / 40, -4.0 / 15, -4.0 / 15, 11.0 / 120};
};

// The 8th-order, 12-stage Runge-Kutta of the DOP853 code, used here at a fixed step without its
// embedded error estimators. Coefficients as in SciPy's scipy/integrate/_ivp/dop853_coefficients.py.
struct Dop853Scheme {
  static constexpr const char* kName = "dop853";
  static constexpr int kOrder = 8;
  static constexpr int kStages = 12;
  static constexpr std::array<double, 12> c{0.0,
                                            0.526001519587677318785587544488e-01,
                                            0.789002279381515978178381316732e-01,
                                            0.118350341907227396726757197510,
                                            0.281649658092772603273242802490,
                                            0.333333333333333333333333333333,
                                            0.25,
                                            0.307692307692307692307692307692,
                                            0.651282051282051282051282051282,
                                            0.6,
                                            0.857142857142857142857142857142,
                                            1.0};
  static constexpr std::array<std::array<double, 12>, 12> a{{
      {},
      {5.26001519587677318785587544488e-2},
      {1.97250569845378994544595329183e-2, 5.91751709536136983633785987549e-2},
      {2.95875854768068491816892993775e-2, 0, 8.87627564304205475450678981324e-2},
      {2.41365134159266685502369798665e-1, 0, -8.84549479328286085344864962717e-1, 9.24834003261792003115737966543e-1},
      {3.7037037037037037037037037037e-2, 0, 0, 1.70828608729473871279604482173e-1, 1.25467687566822425016691814123e-1},
      {3.7109375e-2, 0, 0, 1.70252211019544039314978060272e-1, 6.02165389804559606850219397283e-2, -1.7578125e-2},
      {3.70920001185047927108779319836e-2, 0, 0, 1.70383925712239993810214054705e-1, 1.07262030446373284651809199168e-1,
       -1.53194377486244017527936158236e-2, 8.27378916381402288758473766002e-3},
      {6.24110958716075717114429577812e-1, 0, 0, -3.36089262944694129406857109825, -8.68219346841726006818189891453e-1,
       2.75920996994467083049415600797e1, 2.01540675504778934086186788979e1, -4.34898841810699588477366255144e1},
      {4.77662536438264365890433908527e-1, 0, 0, -2.48811461997166764192642586468, -5.90290826836842996371446475743e-1,
       2.12300514481811942347288949897e1, 1.52792336328824235832596922938e1, -3.32882109689848629194453265587e1,
       -2.03312017085086261358222928593e-2},
      {-9.3714243008598732571704021658e-1, 0, 0, 5.18637242884406370830023853209, 1.09143734899672957818500254654,
       -8.14978701074692612513997267357, -1.85200656599969598641566180701e1, 2.27394870993505042818970056734e1,
       2.49360555267965238987089396762, -3.0467644718982195003823669022},
      {2.27331014751653820792359768449, 0, 0, -1.05344954667372501984066689879e1, -2.00087205822486249909675718444,
       -1.79589318631187989172765950534e1, 2.79488845294199600508499808837e1, -2.85899827713502369474065508674,
       -8.87285693353062954433549289258, 1.23605671757943030647266201528e1, 6.43392746015763530355970484046e-1},
  }};
  static constexpr std::array<double, 12> b{5.42937341165687622380535766363e-2,
                                            0,
                                            0,
                                            0,
                                            0,
                                            4.45031289275240888144113950566,
                                            1.89151789931450038304281599044,
                                            -5.8012039600105847814672114227,
                                            3.1116436695781989440891606237e-1,
                                            -1.52160949662516078556178806805e-1,
                                            2.01365400804030348374776537501e-1,
                                            4.47106157277725905176885569043e-2};
};

// The scheme SteeringProblem integrates with, at the steps ChooseFidelity gives (core/fidelity.h).
// Why DOP853 at 80 steps: on Case A's printed solution its error is below the reference's own, and
// over uniform points of the bounds it is more accurate than the RK4 and RK6 settings tried at a
// fraction of their cost (results/performance/README.md and scaling.md have the figures).
using DefaultScheme = Dop853Scheme;

namespace rollout_detail {

// The distinct stage nodes of a scheme in [0, 1), in order of first use; a node c = 1 is the next
// step's node 0. Index kNodes in NodeOf means "next step, node 0".
template <typename Scheme>
struct Nodes {
  static constexpr int Count() {
    int n = 0;
    for (int s = 0; s < Scheme::kStages; ++s) {
      if (Scheme::c[s] >= 1.0) continue;
      bool seen = false;
      for (int r = 0; r < s; ++r) seen = seen || Scheme::c[r] == Scheme::c[s];
      if (!seen) ++n;
    }
    return n;
  }
  static constexpr int kCount = Count();
  static constexpr std::array<double, kCount> Values() {
    std::array<double, kCount> v{};
    int n = 0;
    for (int s = 0; s < Scheme::kStages; ++s) {
      if (Scheme::c[s] >= 1.0) continue;
      bool seen = false;
      for (int r = 0; r < n; ++r) seen = seen || v[r] == Scheme::c[s];
      if (!seen) v[n++] = Scheme::c[s];
    }
    return v;
  }
  static constexpr std::array<double, kCount> kValues = Values();
  static constexpr int Of(int stage) {
    if (Scheme::c[stage] >= 1.0) return kCount;
    for (int r = 0; r < kCount; ++r)
      if (kValues[r] == Scheme::c[stage]) return r;
    return -1;
  }
};

template <typename T>
inline void SinCos(const T& x, T* s, T* c) {
  using std::cos;
  using std::sin;
  *s = sin(x);
  *c = cos(x);
}
inline void SinCos(double x, double* s, double* c) { ::sincos(x, s, c); }
// One sincos for a Jet instead of the two sin and two cos that sin(Jet) and cos(Jet) would make.
template <int N>
inline void SinCos(const ceres::Jet<double, N>& x, ceres::Jet<double, N>* s, ceres::Jet<double, N>* c) {
  double sa, ca;
  ::sincos(x.a, &sa, &ca);
  s->a = sa;
  s->v = ca * x.v;
  c->a = ca;
  c->v = -sa * x.v;
}

inline double Scalar(double x) { return x; }
template <int N>
inline double Scalar(const ceres::Jet<double, N>& x) {
  return x.a;
}

// sin q and cos q for q near q0, from s0 = sin q0 and c0 = cos q0 by the addition theorem with
// Taylor polynomials of sin d and cos d - 1, d = q - q0: the remainders are below 3e-18 for
// |d| <= 1/8, so the result is sincos(q) to rounding at a third of its cost. Farther: sincos.
inline void SinCosNear(double q, double q0, double s0, double c0, double* s, double* c) {
  const double d = q - q0;
  if (!(std::abs(d) <= 0.125)) {
    ::sincos(q, s, c);
    return;
  }
  const double d2 = d * d;
  const double sd = d * (1.0 + d2 * (-1.0 / 6 + d2 * (1.0 / 120 + d2 * (-1.0 / 5040 + d2 * (1.0 / 362880)))));
  const double cm1 = d2 * (-0.5 + d2 * (1.0 / 24 + d2 * (-1.0 / 720 + d2 * (1.0 / 40320 + d2 * (-1.0 / 3628800)))));
  *s = s0 + (s0 * cm1 + c0 * sd);
  *c = c0 + (c0 * cm1 - s0 * sd);
}
// The same for a Jet: the value as above, the derivative parts from d sin q = cos q dq.
template <int N>
inline void SinCosNear(const ceres::Jet<double, N>& q, double q0, double s0, double c0, ceres::Jet<double, N>* s,
                       ceres::Jet<double, N>* c) {
  double sa, ca;
  SinCosNear(q.a, q0, s0, c0, &sa, &ca);
  s->a = sa;
  s->v = ca * q.v;
  c->a = ca;
  c->v = -sa * q.v;
}

// What the rollout needs of its scalar T beyond arithmetic. Primal is the type of the per-step
// anchors of SinCosNear: double for double and Jet, the whole lane batch for a SIMD batch (whose
// specialisation is in core/batch_lanes.h, so only the per-ISA files see xsimd).
template <typename T>
struct ScalarTraits {
  using Primal = double;
  static double Value(const T& x) { return Scalar(x); }
  static void SinCos(const T& x, T* s, T* c) { rollout_detail::SinCos(x, s, c); }
  static void SinCosPrimal(double x, double* s, double* c) { ::sincos(x, s, c); }
  static void SinCosNear(const T& q, double q0, double s0, double c0, T* s, T* c) {
    rollout_detail::SinCosNear(q, q0, s0, c0, s, c);
  }
};

}  // namespace rollout_detail

// The torque basis of one scheme at N steps and D harmonics over the stage nodes of every step.
class TimeGrid {
 public:
  // The grid of Rk4Scheme (kept for callers that predate the scheme choice).
  TimeGrid(int steps, int harmonics) : TimeGrid(Rk4Scheme{}, steps, harmonics) {}
  template <typename Scheme>
  TimeGrid(Scheme, int steps, int harmonics)
      : TimeGrid(Scheme::kName, rollout_detail::Nodes<Scheme>::kValues, steps, harmonics) {}

  int steps() const { return steps_; }
  int harmonics() const { return d_; }
  const char* scheme() const { return scheme_; }
  int nodes_per_step() const { return nodes_; }
  // Row (step j, node k) holds sin(i 2 pi (j + c_k) / N) for i = 1..D, then the cosines; the row of
  // (N, 0) is t = tf.
  const double* row(int step, int node) const {
    return table_.data() + (static_cast<size_t>(step) * nodes_ + node) * 2 * d_;
  }
  // RK4's layout: row k holds the phase pi k / N (k = 0..2N).
  const double* row(int k) const { return table_.data() + static_cast<size_t>(k) * 2 * d_; }

 private:
  TimeGrid(const char* scheme, std::span<const double> nodes, int steps, int harmonics);
  const char* scheme_;
  int steps_, d_, nodes_;
  std::vector<double> table_;
};

// ---- the explicit Runge-Kutta rollout of a chain (ChainModel<N>; the Pendubot is N = 2) ----

namespace rollout_detail {

// acc = sum_J w_J k_J over the nonzero weights w_J = Weight(J) of one tableau row, J < Count, in
// order; false when the row has none. The zeros are skipped at compile time.
template <typename Weight, int Count, typename T, int N>
inline bool CombineStages(const ChainState<T, N>* k, ChainState<T, N>* acc) {
  bool any = false;
  [&]<int... J>(std::integer_sequence<int, J...>) {
    auto add = [&]<int Ji>(std::integral_constant<int, Ji>) {
      if constexpr (Weight::Of(Ji) != 0.0) {
        constexpr double w = Weight::Of(Ji);
        PENDUBENCH_UNROLL for (int m = 0; m < N; ++m) {
          acc->q[m] = any ? acc->q[m] + w * k[Ji].q[m] : w * k[Ji].q[m];
          acc->dq[m] = any ? acc->dq[m] + w * k[Ji].dq[m] : w * k[Ji].dq[m];
        }
        any = true;
      }
    };
    (add(std::integral_constant<int, J>{}), ...);
    (void)add;  // stage 0 has no terms
  }
  (std::make_integer_sequence<int, Count>{});
  return any;
}

template <typename Scheme, int Row>
struct TableauRow {  // a_Row,J
  static constexpr double Of(int j) { return Scheme::a[Row][j]; }
};
template <typename Scheme>
struct TableauWeights {  // b_J
  static constexpr double Of(int j) { return Scheme::b[j]; }
};

// The body of ChainRolloutSteps below.
template <typename Scheme, int N, typename T, typename Visit>
ChainState<T, N> ChainRolloutBody(const ChainModel<N>& model, const TimeGrid& grid, const JointHarmonics<T>& h,
                                  const ChainState<T, N>& x0, int step_begin, int step_end, Visit&& visit) {
  using Nodes = rollout_detail::Nodes<Scheme>;
  using Traits = rollout_detail::ScalarTraits<T>;
  using P = typename Traits::Primal;
  using X = ChainState<T, N>;
  constexpr int S = Scheme::kStages;
  const int d = grid.harmonics(), n = grid.steps(), joints = h.joints;
  if (std::string_view(grid.scheme()) != Scheme::kName || joints < 1 || h.joint[0].d != d)
    throw std::invalid_argument("Rollout: the time grid was built for another scheme or harmonic count");
  if (step_begin < 0 || step_begin > step_end || step_end > n)
    throw std::invalid_argument("ChainRolloutSteps: the step range must satisfy 0 <= begin <= end <= steps");
  int series_of[N];  // each joint's series, -1 at a passive joint
  {
    int s = 0;
    for (int j = 0; j < N; ++j) series_of[j] = model.active(j) && s < kMaxActiveJoints ? s++ : -1;
    if (s != joints) throw std::invalid_argument("Rollout: one series per active joint is required");
  }
  // At most N - 1 joints are active (one is passive): sized by N, so a Jet rollout zeroes no more
  // series than the chain can have.
  constexpr int kSeries = N - 1 < kMaxActiveJoints ? N - 1 : kMaxActiveJoints;
  if (joints > kSeries) throw std::invalid_argument("Rollout: more series than the chain has active joints");
  T sc[kSeries][kMaxHarmonics], cc[kSeries][kMaxHarmonics];
  for (int m = 0; m < joints; ++m)
    for (int i = 0; i < d; ++i) {
      T si, ci;
      Traits::SinCos(h.joint[m].phi[i], &si, &ci);
      sc[m][i] = h.joint[m].a[i] * ci;
      cc[m][i] = h.joint[m].a[i] * si;
    }
  // Joint by joint (unrolled: each tau[j] stays in a register), zero at a passive joint.
  auto torque = [&](const double* r) {
    std::array<T, N> tau;
    PENDUBENCH_UNROLL for (int j = 0; j < N; ++j) {
      const int m = series_of[j];
      if (m < 0) {
        tau[j] = T(0.0);
        continue;
      }
      T u = sc[m][0] * r[0] + cc[m][0] * r[d];
      for (int i = 1; i < d; ++i) u += sc[m][i] * r[i] + cc[m][i] * r[d + i];
      tau[j] = u;
    }
    return tau;
  };
  std::array<P, N> q0, s0, c0;  // relative angles at the step's start and their sin, cos
  auto f = [&](const X& xs, const std::array<T, N>& tau) {
    if constexpr (N == 2) {  // the closed form takes q2's sin and cos directly (no Pairs to build)
      T s2, c2;
      Traits::SinCosNear(xs.q[1], q0[1], s0[1], c0[1], &s2, &c2);
      return X{xs.dq, model.TwoLinkAccelerations(xs, tau, c2, s2)};
    } else {
      std::array<T, N> sn, cs;
      PENDUBENCH_UNROLL for (int k = 1; k < N; ++k) Traits::SinCosNear(xs.q[k], q0[k], s0[k], c0[k], &sn[k], &cs[k]);
      return X{xs.dq, model.AccelerationsFromPairs(xs, tau, ChainModel<N>::PairsFromRelative(sn, cs))};
    }
  };
  const T dt = (2.0 * M_PI / n) / h.joint[0].w;
  const size_t stride = 2 * static_cast<size_t>(d);
  X x = x0;
  X k[S];
  for (int j = step_begin; j < step_end; ++j) {
    const double* rows = grid.row(j, 0);
    PENDUBENCH_UNROLL for (int m = 1; m < N; ++m) {
      q0[m] = Traits::Value(x.q[m]);
      Traits::SinCosPrimal(q0[m], &s0[m], &c0[m]);
    }
    [&]<int... I>(std::integer_sequence<int, I...>) {
      auto stage = [&]<int Si>(std::integral_constant<int, Si>) {
        X acc;
        const auto tau = torque(rows + Nodes::Of(Si) * stride);
        if (rollout_detail::CombineStages<rollout_detail::TableauRow<Scheme, Si>, Si>(k, &acc)) {
          X xs;
          PENDUBENCH_UNROLL for (int m = 0; m < N; ++m) {
            xs.q[m] = x.q[m] + dt * acc.q[m];
            xs.dq[m] = x.dq[m] + dt * acc.dq[m];
          }
          k[Si] = f(xs, tau);
        } else {
          k[Si] = f(x, tau);
        }
      };
      (stage(std::integral_constant<int, I>{}), ...);
    }
    (std::make_integer_sequence<int, S>{});
    X acc;
    rollout_detail::CombineStages<rollout_detail::TableauWeights<Scheme>, S>(k, &acc);
    PENDUBENCH_UNROLL for (int m = 0; m < N; ++m) {
      x.q[m] += dt * acc.q[m];
      x.dq[m] += dt * acc.dq[m];
    }
    visit(j + 1, dt * double(j + 1), x, torque(grid.row(j + 1, 0)));
  }
  return x;
}

// The stages, the dynamics and SinCosNear inlined into one loop, faster than a call per stage
// (bench/fitness_benchmark.cc measures the chains; the SIMD lanes of core/batch_lanes.h use it too).
template <typename Scheme, int N, typename T, typename Visit>
PENDUBENCH_FLATTEN ChainState<T, N> ChainRolloutFlat(const ChainModel<N>& model, const TimeGrid& grid,
                                                     const JointHarmonics<T>& h, const ChainState<T, N>& x0,
                                                     int step_begin, int step_end, Visit&& visit) {
  return ChainRolloutBody<Scheme>(model, grid, h, x0, step_begin, step_end, std::forward<Visit>(visit));
}

}  // namespace rollout_detail

// Integrates the chain under the open-loop torque of eq. 17 (one series per active joint, all
// sharing w, JointHarmonics) over the grid steps [step_begin, step_end) of one period, from x0 at
// t = step_begin tf / N, and returns the state at t = step_end tf / N: the stages unrolled at
// compile time, the tableau's zeros skipped, the torque from the tabulated basis. The start state
// is T-valued, so a Jet rollout can carry derivatives with respect to it (multiple shooting). The
// sin/cos of the relative angles q_2..q_N (all the dynamics need, ChainModel::Pairs) are taken at
// each step's start and carried to the stages by SinCosNear. visit(step, t, x, tau) is called after
// every step with the joint torques at the step's end (a no-op lambda inlines away). grid must be
// built for Scheme with h's harmonic count and 0 <= step_begin <= step_end <= grid.steps(); throws
// std::invalid_argument otherwise. No heap allocation.
template <typename Scheme, int N, typename T, typename Visit>
ChainState<T, N> ChainRolloutSteps(const ChainModel<N>& model, const TimeGrid& grid, const JointHarmonics<T>& h,
                                   const ChainState<T, N>& x0, int step_begin, int step_end, Visit&& visit) {
  // Flattened for double, and for the Jets of two links (the Pendubot's Jacobians and segments, the
  // hot derivative path of the gradient methods); a longer chain's Jet stages are slow enough that their calls do not
  // matter, and flattening all five sizes would dominate the build.
  if constexpr (std::is_same_v<T, double> || N == 2)
    return rollout_detail::ChainRolloutFlat<Scheme>(model, grid, h, x0, step_begin, step_end,
                                                    std::forward<Visit>(visit));
  else
    return rollout_detail::ChainRolloutBody<Scheme>(model, grid, h, x0, step_begin, step_end,
                                                    std::forward<Visit>(visit));
}

}  // namespace pendubench
