// The planar Pendubot (paper eqs. 1-7): two links in a horizontal plane, joint 1 actuated, joint 2
// passive. Everything here is templated on the scalar so double and ceres::Jet share one piece of math.
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace pendubench {

// Lumped inertia parameters (eq. 4) plus link lengths for the kinematics.
struct ModelParams {
  double a1 = 0, a2 = 0, a3 = 0;  // kg m^2
  double l1 = 1, l2 = 1;          // m, used only by forward and inverse kinematics
};

// Where a link's inertia I is taken about: its centre of mass, or its joint (then Lc enters only a3).
enum class InertiaAbout { kCentreOfMass, kJoint };

struct LinkParams {
  double m = 0;   // kg
  double l = 0;   // m, joint to joint
  double lc = 0;  // m, joint to centre of mass
  double i = 0;   // kg m^2
  InertiaAbout about = InertiaAbout::kCentreOfMass;
};

// Throws std::invalid_argument naming the offending field ("a1", "a2", "l1", ...) unless the
// parameters are finite, a2 > 0, l1, l2 > 0 and a1 a2 > a3^2 (M positive definite for every q2).
void ValidateModel(const ModelParams& p);

// a1 = m1 Lc1^2 + m2 L1^2 + I1, a2 = m2 Lc2^2 + I2, a3 = m2 L1 Lc2 (I about the centre of mass);
// with I about the joint the Lc^2 terms are already inside I. Validated.
ModelParams FromPhysical(const LinkParams& link1, const LinkParams& link2);

template <typename T>
struct State {
  T q1{}, q2{}, dq1{}, dq2{};
};

struct Tip {
  double x = 0, y = 0;
};
struct Angles {
  double q1 = 0, q2 = 0;
};

// The two-link closed forms of eqs. 1-5, shared by PendubotModel and the chain at n = 2
// (ChainModel<2>), so both give the same bits. a = (a1, a2, a3); c2, s2 = cos q2, sin q2.
namespace two_link {

// q'' for M(q2) q'' + H(q, q') = (tau1, tau2) by the 2x2 inverse; a passive joint's torque is 0.
template <typename T>
std::array<T, 2> Accelerations(double a1, double a2, double a3, const T& dq1, const T& dq2, const T& c2, const T& s2,
                               const T& tau1, const T& tau2) {
  const T m11 = a1 + a2 + 2.0 * a3 * c2;
  const T m12 = a2 + a3 * c2;
  const double m22 = a2;
  const T h1 = -a3 * s2 * (2.0 * dq1 * dq2 + dq2 * dq2);
  const T h2 = a3 * s2 * dq1 * dq1;
  const T b1 = tau1 - h1, b2 = tau2 - h2;
  const T inv_det = 1.0 / (m11 * m22 - m12 * m12);
  return {(m22 * b1 - m12 * b2) * inv_det, (m11 * b2 - m12 * b1) * inv_det};
}

// E = 1/2 q'^T M q' (eq. 5).
template <typename T>
T KineticEnergy(double a1, double a2, double a3, const T& dq1, const T& dq2, const T& c2) {
  const T m11 = a1 + a2 + 2.0 * a3 * c2, m12 = a2 + a3 * c2, m22 = T(a2);
  return 0.5 * (m11 * dq1 * dq1 + 2.0 * m12 * dq1 * dq2 + m22 * dq2 * dq2);
}

// L = M11 q1' + M12 q2', the momentum conjugate to q1.
template <typename T>
T AngularMomentum(double a1, double a2, double a3, const T& dq1, const T& dq2, const T& c2) {
  return (a1 + a2 + 2.0 * a3 * c2) * dq1 + (a2 + a3 * c2) * dq2;
}

// E = r1^2 + r2^2 with M = R R^T (Cholesky, R lower triangular), r = R^T q' / sqrt 2.
template <typename T>
void EnergyRoots(double a1, double a2, double a3, const T& dq1, const T& dq2, const T& c2, T* r) {
  using std::sqrt;
  const T m11 = a1 + a2 + 2.0 * a3 * c2;
  const T m12 = a2 + a3 * c2;
  const T l11 = sqrt(m11);
  const T l21 = m12 / l11;
  const T l22 = sqrt(a2 - l21 * l21);
  r[0] = (l11 * dq1 + l21 * dq2) * M_SQRT1_2;
  r[1] = (l22 * dq2) * M_SQRT1_2;
}

}  // namespace two_link

// The joint-space model. Immutable after construction; every method is const and thread-safe.
class PendubotModel {
 public:
  explicit PendubotModel(const ModelParams& p);  // validates
  const ModelParams& params() const { return p_; }

  // x' for M(q) q'' + H(q, q') = (tau1 + d1, 0), solved with the closed-form 2x2 inverse.
  template <typename T>
  State<T> Derivative(const State<T>& x, const T& tau1) const {
    using std::cos;
    using std::sin;
    const T c2 = cos(x.q2), s2 = sin(x.q2);
    return DerivativeSC(x, tau1, c2, s2);
  }

  // The same with cos q2 and sin q2 given (the rollout computes them once per stage).
  template <typename T>
  State<T> DerivativeSC(const State<T>& x, const T& tau1, const T& c2, const T& s2) const {
    const auto ddq = two_link::Accelerations(p_.a1, p_.a2, p_.a3, x.dq1, x.dq2, c2, s2, tau1, T(0.0));
    return {x.dq1, x.dq2, ddq[0], ddq[1]};
  }

  // M(q) as (M11, M12, M22).
  template <typename T>
  std::array<T, 3> Inertia(const T& q2) const {
    using std::cos;
    const T c2 = cos(q2);
    return {p_.a1 + p_.a2 + 2.0 * p_.a3 * c2, p_.a2 + p_.a3 * c2, T(p_.a2)};
  }

  // H(q, q') of eq. 1 as (H1, H2).
  template <typename T>
  std::array<T, 2> Coriolis(const State<T>& x) const {
    using std::sin;
    const T s2 = sin(x.q2);
    return {-p_.a3 * s2 * (2.0 * x.dq1 * x.dq2 + x.dq2 * x.dq2), p_.a3 * s2 * x.dq1 * x.dq1};
  }

  // E = 1/2 q'^T M q' (eq. 5; the arm is horizontal, so there is no potential energy).
  template <typename T>
  T KineticEnergy(const State<T>& x) const {
    using std::cos;
    return two_link::KineticEnergy(p_.a1, p_.a2, p_.a3, x.dq1, x.dq2, T(cos(x.q2)));
  }

  // L = M11 q1' + M12 q2', the momentum conjugate to q1; dL/dt = tau1 + d1 (eq. 11).
  template <typename T>
  T AngularMomentum(const State<T>& x) const {
    using std::cos;
    return two_link::AngularMomentum(p_.a1, p_.a2, p_.a3, x.dq1, x.dq2, T(cos(x.q2)));
  }

  // Left-hand side of the passive-joint constraint (eq. 7): M12 q1'' + M22 q2'' + H2, zero on any
  // trajectory of the model.
  template <typename T>
  T PassiveJointResidual(const State<T>& x, const T& ddq1, const T& ddq2) const {
    const auto m = Inertia(x.q2);
    return m[1] * ddq1 + m[2] * ddq2 + Coriolis(x)[1];
  }

  // x = L1 sin q1 + L2 sin(q1 + q2), y = L1 cos q1 + L2 cos(q1 + q2) (eq. 6, typo fixed).
  Tip ForwardKinematics(double q1, double q2) const;
  // Both elbow branches: [0] has q2 >= 0, [1] has q2 <= 0. Throws std::invalid_argument when the
  // tip lies outside the annulus |L1 - L2| <= r <= L1 + L2.
  std::array<Angles, 2> InverseKinematics(Tip tip) const;

 private:
  ModelParams p_;
};

// ---- planar chains of n links (n = 2..kMaxLinks), any set of passive joints ----
//
// Joints are numbered from the base, q_j is the angle of link j relative to link j-1 (relative
// angles, as above), phi_k = q_1 + ... + q_k the absolute angle of link k. In absolute angles the
// kinetic energy is T = 1/2 sum_ik mu_ik cos(phi_i - phi_k) phi_i' phi_k' with
//   mu_kk = I_k + m_k Lc_k^2 + L_k^2 (m_{k+1} + ... + m_n)          (I_k about the centre of mass)
//   mu_ik = L_i (m_k Lc_k + L_k (m_{k+1} + ... + m_n)),  i < k,
// and Lagrange's equations give M_abs(phi) phi'' + h(phi, phi') = tau_abs with
//   M_abs_ik = mu_ik cos(phi_i - phi_k),  h_i = sum_k mu_ik sin(phi_i - phi_k) phi_k'^2,
//   tau_abs_i = tau_i - tau_{i+1}  (joint j's torque acts on link j and, reacting, on link j-1).
// In relative angles M(q) = S^T M_abs S and H = S^T h, S the lower triangle of ones (phi = S q).
// For n = 2: mu = [[a1, a3], [a3, a2]], and M, H are eqs. 2-3.

inline constexpr int kMaxLinks = 6;

// The chain's loops over links and pairs run at most kMaxLinks times with bounds known at compile
// time; unrolled, their small arrays live in registers (GCC at -O2 keeps them as loops in memory,
// on the rollout's critical path).
#define PENDUBENCH_UNROLL _Pragma("GCC unroll 8")

// The chain's coefficients and which joints carry no actuator. Built by ChainFromLinks or
// ChainFromLumped, which validate.
struct ChainParams {
  int links = 0;
  std::array<std::array<double, kMaxLinks>, kMaxLinks> mu{};  // kg m^2, symmetric
  std::array<double, kMaxLinks> length_m{};                   // joint to joint, for the kinematics
  std::vector<int> passive;                                   // 1-based joint numbers, ascending
  bool IsPassive(int joint) const;                            // 1-based
  std::vector<int> active() const;                            // 1-based, ascending
  // The paper's arm: two links, joint 2 passive (what the disturbance observer of eqs. 20-22 is for).
  bool IsPaperArm() const { return links == 2 && passive == std::vector<int>{2}; }
};

// From physical link data, base first. Throws std::invalid_argument naming the field
// ("links[1].m", "passive") unless n is in 2..kMaxLinks, every m, L > 0, Lc finite, I >= 0 with the
// centre-of-mass inertia I - m Lc^2 >= 0 when I is about the joint, every passive joint exists,
// at least one joint is passive and one active, and M is positive definite for every q (each link
// has inertia about its centre of mass or a centre of mass off its joint).
ChainParams ChainFromLinks(const std::vector<LinkParams>& links, std::vector<int> passive);
// The paper's lumped two-link model (validated by ValidateModel), joint 2 passive.
ChainParams ChainFromLumped(const ModelParams& p);
// The inverse for two links: (a1, a2, a3) = (mu_11, mu_22, mu_21) and the lengths. Throws
// std::invalid_argument unless p has two links.
ModelParams LumpedFromChain(const ChainParams& p);
// Two links with joint 1 passive, from rest: the angular momentum about the base,
// M11(q2) q1' + M12(q2) q2', has no torque to change it, so it stays zero and q1 follows q2:
// q1(tf) = q1(0) - integral from q2(0) to q2(tf) of M12 / M11 dq2 (M11 = mu11 + mu22 + 2 mu21 cos q2,
// M12 = mu22 + mu21 cos q2). The q1 the arm reaches when q2 goes from q2_start to q2_end, by
// composite Simpson (error far below 1e-12). Also the slope dq1/dq2 = -M12/M11 at q2_end in *slope.
// Throws std::invalid_argument unless p has two links with joint 1 passive.
double PassiveFirstReachableQ1(const ChainParams& p, double q1_start, double q2_start, double q2_end,
                               double* slope = nullptr);
// Both elbow branches of a two-link chain reaching `tip` (PendubotModel::InverseKinematics).
std::array<Angles, 2> TwoLinkInverseKinematics(const ChainParams& p, Tip tip);

template <typename T, int N>
struct ChainState {
  std::array<T, N> q{}, dq{};  // relative angles, rad, and their rates, rad/s
};

// The chain's dynamics for a fixed n. Immutable; every method is const and thread-safe; no heap.
template <int N>
class ChainModel {
 public:
  static_assert(N >= 2 && N <= kMaxLinks);
  explicit ChainModel(const ChainParams& p) : params_(p) {
    for (int i = 0; i < N; ++i)
      for (int k = 0; k < N; ++k) mu_[i][k] = p.mu[i][k];
    for (int j = 0; j < N; ++j) active_[j] = !p.IsPassive(j + 1);
    inv_mu00_ = 1.0 / mu_[0][0];
  }
  const ChainParams& params() const { return params_; }
  bool active(int j) const { return active_[j]; }  // 0-based

  // cos and sin of phi_i - phi_k = q_{k+1} + ... + q_i for i > k (the lower triangle): the angle
  // between two links is a sum of relative angles, so the N - 1 sincos of q_2..q_N serve all
  // N (N - 1) / 2 pairs (no gravity: the chain's orientation as a whole never enters the dynamics).
  template <typename T>
  struct Pairs {
    T c[N][N], s[N][N];
  };

  // From s[j] = sin q_j, c[j] = cos q_j of the relative angles (0-based j = 1..N-1; index 0
  // unused), by the addition theorem: angle(i, k) = angle(i, k + 1) + q_{k+1}.
  template <typename T>
  static Pairs<T> PairsFromRelative(const std::array<T, N>& s, const std::array<T, N>& c) {
    Pairs<T> p;
    PENDUBENCH_UNROLL for (int i = 1; i < N; ++i) {
      p.c[i][i - 1] = c[i];
      p.s[i][i - 1] = s[i];
      PENDUBENCH_UNROLL for (int k = i - 2; k >= 0; --k) {
        p.c[i][k] = p.c[i][k + 1] * c[k + 1] - p.s[i][k + 1] * s[k + 1];
        p.s[i][k] = p.s[i][k + 1] * c[k + 1] + p.c[i][k + 1] * s[k + 1];
      }
    }
    return p;
  }

  template <typename T>
  static Pairs<T> PairsOf(const std::array<T, N>& q) {
    using std::cos;
    using std::sin;
    std::array<T, N> s, c;
    PENDUBENCH_UNROLL for (int k = 1; k < N; ++k) {
      s[k] = sin(q[k]);
      c[k] = cos(q[k]);
    }
    return PairsFromRelative(s, c);
  }

  // M_abs = L D L^T with L unit lower triangular (l[i][k], k < i). M_abs's diagonal mu_ii is
  // constant, so D_0 = mu_00 and its inverse are too: d[0] and inv_d[0] are left unset, and N - 1
  // divisions remain.
  template <typename T>
  void FactorAbsoluteInertia(const Pairs<T>& p, T (&l)[N][N], T (&d)[N], T (&inv_d)[N]) const {
    T g[N][N];  // g_ik = L_ik D_k = M_ik - sum_{m<k} g_im L_km (k < i)
    PENDUBENCH_UNROLL for (int i = 1; i < N; ++i) {
      g[i][0] = mu_[i][0] * p.c[i][0];
      l[i][0] = g[i][0] * inv_mu00_;
      PENDUBENCH_UNROLL for (int k = 1; k < i; ++k) {
        g[i][k] = mu_[i][k] * p.c[i][k];
        PENDUBENCH_UNROLL for (int m = 0; m < k; ++m) g[i][k] -= g[i][m] * l[k][m];
        l[i][k] = g[i][k] * inv_d[k];
      }
      d[i] = mu_[i][i] - g[i][0] * l[i][0];  // D_i = M_ii - sum_{m<i} g_im L_im
      PENDUBENCH_UNROLL for (int m = 1; m < i; ++m) d[i] -= g[i][m] * l[i][m];
      inv_d[i] = 1.0 / d[i];
    }
  }

  // q'' for M(q) q'' + H(q, q') = tau (joint torques, zero at passive joints), given the link
  // pairs' trigonometry. Solved in absolute angles, M_abs phi'' = tau_abs - h, by LDL^T.
  template <typename T>
  std::array<T, N> AccelerationsFromPairs(const ChainState<T, N>& x, const std::array<T, N>& tau,
                                          const Pairs<T>& p) const {
    if constexpr (N == 2)
      return TwoLinkAccelerations(x, tau, p.c[1][0], p.s[1][0]);
    else
      return AccelerationsByFactorisation(x, tau, p);
  }

  // The general solve, for every N (the rollout takes it for N > 2; tests compare it with the
  // closed form at N = 2).
  template <typename T>
  std::array<T, N> AccelerationsByFactorisation(const ChainState<T, N>& x, const std::array<T, N>& tau,
                                                const Pairs<T>& p) const {
    std::array<T, N> dphi2, b;  // phi_k'^2 and the right-hand side tau_abs - h
    {
      T dphi = x.dq[0];
      PENDUBENCH_UNROLL for (int k = 0; k < N; ++k) {
        if (k > 0) dphi = dphi + x.dq[k];
        dphi2[k] = dphi * dphi;
        b[k] = k + 1 < N ? tau[k] - tau[k + 1] : tau[k];
      }
    }
    PENDUBENCH_UNROLL for (int i = 1; i < N; ++i) PENDUBENCH_UNROLL for (int k = 0; k < i; ++k) {
      const T w = mu_[i][k] * p.s[i][k];
      b[i] -= w * dphi2[k];
      b[k] += w * dphi2[i];
    }
    T l[N][N], d[N], inv_d[N];
    FactorAbsoluteInertia(p, l, d, inv_d);
    // L y = b, then D z = y, then L^T phi'' = z (in place); q'' = S^-1 phi''.
    PENDUBENCH_UNROLL for (int i = 1; i < N; ++i) PENDUBENCH_UNROLL for (int m = 0; m < i; ++m) b[i] -= l[i][m] * b[m];
    b[0] = b[0] * inv_mu00_;
    PENDUBENCH_UNROLL for (int i = 1; i < N; ++i) b[i] = b[i] * inv_d[i];
    PENDUBENCH_UNROLL for (int i = N - 2; i >= 0; --i) PENDUBENCH_UNROLL for (int m = i + 1; m < N; ++m) b[i] -=
        l[m][i] * b[m];
    std::array<T, N> ddq;
    ddq[0] = b[0];
    PENDUBENCH_UNROLL for (int k = 1; k < N; ++k) ddq[k] = b[k] - b[k - 1];
    return ddq;
  }

  // n = 2: the paper's closed forms (two_link::, with a1 = mu_11, a2 = mu_22, a3 = mu_21 1-based)
  // instead of the factorisation: the Pendubot gives the same bits as through PendubotModel.
  template <typename T>
  std::array<T, 2> TwoLinkAccelerations(const ChainState<T, 2>& x, const std::array<T, 2>& tau, const T& c2,
                                        const T& s2) const {
    return two_link::Accelerations(mu_[0][0], mu_[1][1], mu_[1][0], x.dq[0], x.dq[1], c2, s2, tau[0], tau[1]);
  }

  // E as a sum of squares, E = sum_i r_i^2 (N entries): the least-squares form of the fitness. n = 2:
  // two_link::EnergyRoots (Cholesky of the relative-angle inertia); otherwise M_abs = L D L^T and
  // r_i = sqrt(D_i / 2) (L^T phi')_i.
  template <typename T>
  void EnergyRoots(const ChainState<T, N>& x, T* r) const {
    using std::cos;
    using std::sqrt;
    if constexpr (N == 2) {
      two_link::EnergyRoots(mu_[0][0], mu_[1][1], mu_[1][0], x.dq[0], x.dq[1], T(cos(x.q[1])), r);
    } else {
      std::array<T, N> dphi;
      dphi[0] = x.dq[0];
      for (int k = 1; k < N; ++k) dphi[k] = dphi[k - 1] + x.dq[k];
      T l[N][N], d[N], inv_d[N];
      FactorAbsoluteInertia(PairsOf(x.q), l, d, inv_d);
      d[0] = T(mu_[0][0]);
      for (int i = 0; i < N; ++i) {
        T v = dphi[i];
        for (int m = i + 1; m < N; ++m) v += l[m][i] * dphi[m];
        r[i] = sqrt(0.5 * d[i]) * v;
      }
    }
  }

  template <typename T>
  std::array<T, N> Accelerations(const ChainState<T, N>& x, const std::array<T, N>& tau) const {
    return AccelerationsFromPairs(x, tau, PairsOf(x.q));
  }

  // M_abs(phi) (full, symmetric): M_abs_ik = mu_ik cos(phi_i - phi_k).
  template <typename T>
  std::array<std::array<T, N>, N> AbsoluteInertia(const Pairs<T>& p) const {
    std::array<std::array<T, N>, N> m;
    for (int i = 0; i < N; ++i) {
      m[i][i] = T(mu_[i][i]);
      for (int k = 0; k < i; ++k) m[i][k] = m[k][i] = mu_[i][k] * p.c[i][k];
    }
    return m;
  }

  // M(q) = S^T M_abs S in relative angles.
  template <typename T>
  std::array<std::array<T, N>, N> Inertia(const std::array<T, N>& q) const {
    const auto ma = AbsoluteInertia(PairsOf(q));
    std::array<std::array<T, N>, N> m;
    for (int j = 0; j < N; ++j)
      for (int l = 0; l < N; ++l) {
        T v(0.0);
        for (int i = j; i < N; ++i)
          for (int k = l; k < N; ++k) v += ma[i][k];
        m[j][l] = v;
      }
    return m;
  }

  // H(q, q') = S^T h in relative angles: M(q) q'' + H = tau, h_i = sum_k mu_ik sin(phi_i - phi_k) phi_k'^2.
  template <typename T>
  std::array<T, N> Coriolis(const ChainState<T, N>& x) const {
    const Pairs<T> p = PairsOf(x.q);
    std::array<T, N> dphi, h;
    dphi[0] = x.dq[0];
    for (int k = 1; k < N; ++k) dphi[k] = dphi[k - 1] + x.dq[k];
    for (int i = 0; i < N; ++i) h[i] = T(0.0);
    for (int i = 1; i < N; ++i)
      for (int k = 0; k < i; ++k) {  // sin(phi_k - phi_i) = -sin(phi_i - phi_k)
        h[i] += mu_[i][k] * p.s[i][k] * dphi[k] * dphi[k];
        h[k] -= mu_[i][k] * p.s[i][k] * dphi[i] * dphi[i];
      }
    std::array<T, N> out;
    T acc(0.0);
    for (int j = N - 1; j >= 0; --j) {
      acc += h[j];
      out[j] = acc;
    }
    return out;
  }

  // E = 1/2 q'^T M q' = 1/2 phi'^T M_abs phi' (no potential energy: the chain is horizontal).
  template <typename T>
  T KineticEnergy(const ChainState<T, N>& x) const {
    using std::cos;
    if constexpr (N == 2)
      return two_link::KineticEnergy(mu_[0][0], mu_[1][1], mu_[1][0], x.dq[0], x.dq[1], T(cos(x.q[1])));
    std::array<T, N> dphi;
    dphi[0] = x.dq[0];
    for (int k = 1; k < N; ++k) dphi[k] = dphi[k - 1] + x.dq[k];
    const auto ma = AbsoluteInertia(PairsOf(x.q));
    T e(0.0);
    for (int i = 0; i < N; ++i)
      for (int k = 0; k < N; ++k) e += ma[i][k] * dphi[i] * dphi[k];
    return 0.5 * e;
  }

  // The momentum conjugate to q1, the chain's angular momentum about joint 1: sum_i (M_abs phi')_i.
  // dL/dt = tau_1 (eq. 11 generalised); L is conserved when joint 1 is passive.
  template <typename T>
  T AngularMomentum(const ChainState<T, N>& x) const {
    using std::cos;
    if constexpr (N == 2)
      return two_link::AngularMomentum(mu_[0][0], mu_[1][1], mu_[1][0], x.dq[0], x.dq[1], T(cos(x.q[1])));
    const auto m = Inertia(x.q);
    T l(0.0);
    for (int k = 0; k < N; ++k) l += m[0][k] * x.dq[k];
    return l;
  }

  // The tip: x = sum_k L_k sin phi_k, y = sum_k L_k cos phi_k (eq. 6's convention).
  Tip ForwardKinematics(const std::array<double, N>& q) const {
    Tip t;
    double phi = 0;
    for (int k = 0; k < N; ++k) {
      phi += q[k];
      t.x += params_.length_m[k] * std::sin(phi);
      t.y += params_.length_m[k] * std::cos(phi);
    }
    return t;
  }

 private:
  ChainParams params_;
  double mu_[N][N];
  double inv_mu00_;
  bool active_[N];
};

}  // namespace pendubench
