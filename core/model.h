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
    const T m11 = p_.a1 + p_.a2 + 2.0 * p_.a3 * c2;
    const T m12 = p_.a2 + p_.a3 * c2;
    const double m22 = p_.a2;
    const T h1 = -p_.a3 * s2 * (2.0 * x.dq1 * x.dq2 + x.dq2 * x.dq2);
    const T h2 = p_.a3 * s2 * x.dq1 * x.dq1;
    const T b1 = tau1 - h1, b2 = -h2;
    const T inv_det = 1.0 / (m11 * m22 - m12 * m12);
    State<T> d;
    d.q1 = x.dq1;
    d.q2 = x.dq2;
    d.dq1 = (m22 * b1 - m12 * b2) * inv_det;
    d.dq2 = (m11 * b2 - m12 * b1) * inv_det;
    return d;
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
    const auto m = Inertia(x.q2);
    return 0.5 * (m[0] * x.dq1 * x.dq1 + 2.0 * m[1] * x.dq1 * x.dq2 + m[2] * x.dq2 * x.dq2);
  }

  // L = M11 q1' + M12 q2', the momentum conjugate to q1; dL/dt = tau1 + d1 (eq. 11).
  template <typename T>
  T AngularMomentum(const State<T>& x) const {
    const auto m = Inertia(x.q2);
    return m[0] * x.dq1 + m[1] * x.dq2;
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

// The chain's coefficients and which joints carry no actuator. Built by ChainFromLinks or
// ChainFromLumped, which validate.
struct ChainParams {
  int links = 0;
  std::array<std::array<double, kMaxLinks>, kMaxLinks> mu{};  // kg m^2, symmetric
  std::array<double, kMaxLinks> length_m{};                   // joint to joint, for the kinematics
  std::vector<int> passive;                                   // 1-based joint numbers, ascending
  bool IsPassive(int joint) const;                            // 1-based
  std::vector<int> active() const;                            // 1-based, ascending
};

// From physical link data, base first. Throws std::invalid_argument naming the field
// ("links[1].m", "passive") unless n is in 2..kMaxLinks, every m, L > 0, Lc finite, I >= 0 with the
// centre-of-mass inertia I - m Lc^2 >= 0 when I is about the joint, every passive joint exists,
// at least one joint is passive and one active, and M is positive definite for every q (each link
// has inertia about its centre of mass or a centre of mass off its joint).
ChainParams ChainFromLinks(const std::vector<LinkParams>& links, std::vector<int> passive);
// The paper's lumped two-link model (validated by ValidateModel), joint 2 passive.
ChainParams ChainFromLumped(const ModelParams& p);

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
  }
  const ChainParams& params() const { return params_; }
  bool active(int j) const { return active_[j]; }  // 0-based

  // Absolute angles' sines and cosines from relative angles, the way the rollout passes them.
  template <typename T>
  static void AbsoluteSinCos(const std::array<T, N>& q, std::array<T, N>* s, std::array<T, N>* c) {
    using std::cos;
    using std::sin;
    T phi = q[0];
    for (int k = 0; k < N; ++k) {
      if (k > 0) phi = phi + q[k];
      (*s)[k] = sin(phi);
      (*c)[k] = cos(phi);
    }
  }

  // q'' for M(q) q'' + H(q, q') = tau (joint torques, zero at passive joints), given sin and cos of
  // the absolute angles. Solved in absolute angles by an LDL^T factorisation of M_abs.
  template <typename T>
  std::array<T, N> AccelerationsSC(const ChainState<T, N>& x, const std::array<T, N>& tau, const std::array<T, N>& s,
                                   const std::array<T, N>& c) const {
    std::array<T, N> dphi;
    dphi[0] = x.dq[0];
    for (int k = 1; k < N; ++k) dphi[k] = dphi[k - 1] + x.dq[k];
    T m[N][N];  // M_abs, lower triangle used
    std::array<T, N> b;
    for (int i = 0; i < N; ++i) {
      b[i] = i + 1 < N ? tau[i] - tau[i + 1] : tau[i];
      m[i][i] = T(mu_[i][i]);
    }
    for (int i = 0; i < N; ++i)
      for (int k = 0; k < i; ++k) {
        const T cik = c[i] * c[k] + s[i] * s[k];  // cos(phi_i - phi_k)
        const T sik = s[i] * c[k] - c[i] * s[k];  // sin(phi_i - phi_k)
        m[i][k] = mu_[i][k] * cik;
        const T w = mu_[i][k] * sik;
        b[i] -= w * (dphi[k] * dphi[k]);
        b[k] += w * (dphi[i] * dphi[i]);
      }
    // LDL^T in place: m[i][k] (k < i) becomes L_ik, m[i][i] becomes D_i.
    for (int i = 0; i < N; ++i) {
      for (int k = 0; k < i; ++k) {
        T v = m[i][k];
        for (int l = 0; l < k; ++l) v -= m[i][l] * m[k][l] * m[l][l];
        m[i][k] = v / m[k][k];
      }
      T d = m[i][i];
      for (int l = 0; l < i; ++l) d -= m[i][l] * m[i][l] * m[l][l];
      m[i][i] = d;
    }
    std::array<T, N> y = b;
    for (int i = 1; i < N; ++i)
      for (int l = 0; l < i; ++l) y[i] -= m[i][l] * y[l];
    for (int i = 0; i < N; ++i) y[i] = y[i] / m[i][i];
    for (int i = N - 2; i >= 0; --i)
      for (int l = i + 1; l < N; ++l) y[i] -= m[l][i] * y[l];
    std::array<T, N> ddq;
    ddq[0] = y[0];
    for (int k = 1; k < N; ++k) ddq[k] = y[k] - y[k - 1];
    return ddq;
  }

  template <typename T>
  std::array<T, N> Accelerations(const ChainState<T, N>& x, const std::array<T, N>& tau) const {
    std::array<T, N> s, c;
    AbsoluteSinCos(x.q, &s, &c);
    return AccelerationsSC(x, tau, s, c);
  }

  // M_abs(phi) (full, symmetric) from the absolute sines and cosines.
  template <typename T>
  std::array<std::array<T, N>, N> AbsoluteInertia(const std::array<T, N>& s, const std::array<T, N>& c) const {
    std::array<std::array<T, N>, N> m;
    for (int i = 0; i < N; ++i)
      for (int k = 0; k < N; ++k) m[i][k] = i == k ? T(mu_[i][i]) : mu_[i][k] * (c[i] * c[k] + s[i] * s[k]);
    return m;
  }

  // M(q) = S^T M_abs S in relative angles.
  template <typename T>
  std::array<std::array<T, N>, N> Inertia(const std::array<T, N>& q) const {
    std::array<T, N> s, c;
    AbsoluteSinCos(q, &s, &c);
    const auto ma = AbsoluteInertia(s, c);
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

  // H(q, q') = S^T h in relative angles: M(q) q'' + H = tau.
  template <typename T>
  std::array<T, N> Coriolis(const ChainState<T, N>& x) const {
    std::array<T, N> s, c, dphi, h;
    AbsoluteSinCos(x.q, &s, &c);
    dphi[0] = x.dq[0];
    for (int k = 1; k < N; ++k) dphi[k] = dphi[k - 1] + x.dq[k];
    for (int i = 0; i < N; ++i) {
      h[i] = T(0.0);
      for (int k = 0; k < N; ++k)
        if (k != i) h[i] += mu_[i][k] * (s[i] * c[k] - c[i] * s[k]) * dphi[k] * dphi[k];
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
    std::array<T, N> s, c, dphi;
    AbsoluteSinCos(x.q, &s, &c);
    dphi[0] = x.dq[0];
    for (int k = 1; k < N; ++k) dphi[k] = dphi[k - 1] + x.dq[k];
    const auto ma = AbsoluteInertia(s, c);
    T e(0.0);
    for (int i = 0; i < N; ++i)
      for (int k = 0; k < N; ++k) e += ma[i][k] * dphi[i] * dphi[k];
    return 0.5 * e;
  }

  // The momentum conjugate to q1, the chain's angular momentum about joint 1: sum_i (M_abs phi')_i.
  // dL/dt = tau_1 (eq. 11 generalised); L is conserved when joint 1 is passive.
  template <typename T>
  T AngularMomentum(const ChainState<T, N>& x) const {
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
  bool active_[N];
};

}  // namespace pendubench
