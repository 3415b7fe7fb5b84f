// The planar Pendubot (paper eqs. 1-7): two links in a horizontal plane, joint 1 actuated, joint 2
// passive. Everything here is templated on the scalar so double and ceres::Jet share one piece of math.
#pragma once

#include <array>
#include <cmath>
#include <string>

namespace pendubench {

// Lumped inertia parameters (eq. 4) plus link lengths for the kinematics.
struct ModelParams {
  double a1 = 0, a2 = 0, a3 = 0;  // kg m^2
  double l1 = 1, l2 = 1;          // m, used only by forward and inverse kinematics
};

// Where a link's inertia I is taken about: its centre of mass, or its joint (then Lc enters only a3).
enum class InertiaAbout { kCentreOfMass, kJoint };

struct LinkParams {
  double m = 0;    // kg
  double l = 0;    // m, joint to joint
  double lc = 0;   // m, joint to centre of mass
  double i = 0;    // kg m^2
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

}  // namespace pendubench
