// The open-loop torque (eqs. 9, 16-17): u(t) = sum_{i=1..D} A_i sin(i w t + phi_i) on [0, tf),
// tf = 2 pi / w, zero from tf on. The constant term A0 vanishes by the angular-momentum argument
// (eqs. 12-15). ControllerLayout maps an optimizer's decision vector theta to (w, A_i, phi_i).
#pragma once

#include <cmath>
#include <span>
#include <string>
#include <vector>

namespace pendubench {

inline constexpr int kMaxHarmonics = 16;
// An n-link chain (n <= 6) with at least one passive joint has at most 5 active joints.
inline constexpr int kMaxActiveJoints = 5;

// The full harmonic parameter set, any scalar type.
template <typename T>
struct Harmonics {
  int d = 0;               // number of harmonics D
  T w{};                   // fundamental frequency, rad/s
  T a[kMaxHarmonics]{};    // amplitudes A_i, N m
  T phi[kMaxHarmonics]{};  // phases phi_i, rad
};

// One series per active joint of a chain, all sharing w (and so tf): joint[k] drives the k-th
// active joint (ascending joint number).
template <typename T>
struct JointHarmonics {
  int joints = 0;
  Harmonics<T> joint[kMaxActiveJoints];
};

// u(t) for t in [0, tf), 0 for t >= tf (eq. 9). Reference implementation: one sin per harmonic.
template <typename T>
T FourierTorque(const Harmonics<T>& h, double t) {
  using std::sin;
  const T tf = 2.0 * M_PI / h.w;
  if (t < 0.0 || !(T(t) < tf)) return T(0.0);
  T u(0.0);
  for (int i = 0; i < h.d; ++i) u += h.a[i] * sin(double(i + 1) * h.w * t + h.phi[i]);
  return u;
}

struct Bounds {
  std::vector<double> lower, upper;
};

// One entry of the full parameter list (w, A1..AD, phi1..phiD; for several active joints w, then per
// joint j: Aj_1..Aj_D, phij_1..phij_D).
struct ParameterSpec {
  std::string name;  // "w", "A3", "phi2": the CSV column and TOML key
  bool free = true;  // false: held at `value`
  double value = 0;  // the fixed value, or a default starting point when free
  double lower = 0, upper = 0;
};

// Which harmonic parameters are free, which fixed, and the bounds of the free ones. The decision
// vector theta lists the free parameters in the order w, A1..AD, phi1..phiD.
class ControllerLayout {
 public:
  // The paper's layout for D harmonics: phi1 = 0 fixed, everything else free; w in [w_lo, w_hi],
  // A_i in [-a_max, a_max] (A1 must be allowed to be negative once phi1 is fixed), phi in [0, 2 pi].
  static ControllerLayout Paper(int harmonics, double w_lo = 2.0, double w_hi = 10.0, double a_max = 10.0);

  // Validates: 1 <= D <= kMaxHarmonics, w bounded away from 0, lower <= upper, fixed values inside
  // reason. Throws std::invalid_argument naming the parameter.
  explicit ControllerLayout(std::vector<ParameterSpec> full);
  // For a chain: one series per active joint (1-based joint numbers, ascending), full = w, then per
  // joint its D amplitudes and D phases, named by ParameterNames.
  ControllerLayout(std::vector<ParameterSpec> full, std::vector<int> active_joints);

  // w, then A1..AD, phi1..phiD for one active joint; for several, Aj_i and phij_i (joint j,
  // harmonic i) joint by joint.
  static std::vector<std::string> ParameterNames(int harmonics, const std::vector<int>& active_joints);

  int harmonics() const { return d_; }
  // The joints the series drive (1-based); {1} for the paper's layout.
  const std::vector<int>& active_joints() const { return active_joints_; }
  int num_series() const { return static_cast<int>(active_joints_.size()); }
  int num_free() const { return static_cast<int>(free_index_.size()); }
  // Position in parameters() of each free entry, in theta's order.
  const std::vector<int>& free_positions() const { return free_index_; }
  const std::vector<ParameterSpec>& parameters() const { return full_; }  // all 1 + 2D
  std::vector<std::string> free_names() const;
  // Per free parameter, 2 pi for a phase (the torque is 2 pi-periodic in it), 0 for w and amplitudes.
  std::vector<double> free_periods() const;
  Bounds bounds() const;  // of theta
  std::vector<double> midpoint() const;

  // theta (free parameters) -> full harmonic set. Templated so Jets flow through.
  template <typename T>
  Harmonics<T> Expand(const T* theta) const {
    Harmonics<T> h;
    h.d = d_;
    T* slots[1 + 2 * kMaxHarmonics];
    slots[0] = &h.w;
    for (int i = 0; i < d_; ++i) {
      slots[1 + i] = &h.a[i];
      slots[1 + d_ + i] = &h.phi[i];
    }
    int k = 0;
    for (int j = 0; j < 1 + 2 * d_; ++j) *slots[j] = full_[j].free ? theta[k++] : T(full_[j].value);
    return h;
  }
  // theta -> one series per active joint. Templated so Jets flow through.
  template <typename T>
  JointHarmonics<T> ExpandJoints(const T* theta) const {
    JointHarmonics<T> h;
    h.joints = num_series();
    int k = 0;
    const T w = full_[0].free ? theta[k++] : T(full_[0].value);
    for (int s = 0; s < h.joints; ++s) {
      Harmonics<T>& hs = h.joint[s];
      hs.d = d_;
      hs.w = w;
      const int base = 1 + 2 * d_ * s;
      for (int i = 0; i < d_; ++i) hs.a[i] = full_[base + i].free ? theta[k++] : T(full_[base + i].value);
      for (int i = 0; i < d_; ++i) hs.phi[i] = full_[base + d_ + i].free ? theta[k++] : T(full_[base + d_ + i].value);
    }
    return h;
  }
  // Full values (w, A1..AD, phi1..phiD) for a theta: for reports and solution files.
  std::vector<double> FullValues(std::span<const double> theta) const;
  // Inverse of FullValues on the free entries; throws if a fixed entry disagrees with the layout.
  std::vector<double> ThetaFromFull(std::span<const double> full) const;

 private:
  int d_ = 0;
  std::vector<ParameterSpec> full_;
  std::vector<int> active_joints_{1};
  std::vector<int> free_index_;  // positions in full_ of the free entries
};

}  // namespace pendubench
