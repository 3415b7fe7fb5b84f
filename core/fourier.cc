#include "core/fourier.h"

#include <numbers>
#include <sstream>
#include <stdexcept>

namespace pendubench {

ControllerLayout ControllerLayout::Paper(int harmonics, double w_lo, double w_hi, double a_max) {
  std::vector<ParameterSpec> full;
  full.push_back({"w", true, 0.5 * (w_lo + w_hi), w_lo, w_hi});
  for (int i = 1; i <= harmonics; ++i) full.push_back({"A" + std::to_string(i), true, 0.0, -a_max, a_max});
  for (int i = 1; i <= harmonics; ++i)
    full.push_back({"phi" + std::to_string(i), i != 1, i == 1 ? 0.0 : M_PI, 0.0, 2 * M_PI});
  return ControllerLayout(std::move(full));
}

ControllerLayout::ControllerLayout(std::vector<ParameterSpec> full) : ControllerLayout(std::move(full), {1}) {}

std::vector<std::string> ControllerLayout::ParameterNames(int harmonics, const std::vector<int>& active_joints) {
  std::vector<std::string> names{"w"};
  const bool one = active_joints.size() == 1;
  for (int j : active_joints) {
    const std::string suffix = one ? "" : std::to_string(j) + "_";
    for (int i = 1; i <= harmonics; ++i) names.push_back("A" + suffix + std::to_string(i));
    for (int i = 1; i <= harmonics; ++i) names.push_back("phi" + suffix + std::to_string(i));
  }
  return names;
}

ControllerLayout::ControllerLayout(std::vector<ParameterSpec> full, std::vector<int> active_joints)
    : full_(std::move(full)), active_joints_(std::move(active_joints)) {
  const int joints = static_cast<int>(active_joints_.size());
  if (joints < 1 || joints > kMaxActiveJoints)
    throw std::invalid_argument("controller layout needs 1 to " + std::to_string(kMaxActiveJoints) +
                                " active joints, got " + std::to_string(joints));
  if (full_.size() < 1 + 2 * static_cast<size_t>(joints) || (full_.size() - 1) % (2 * joints) != 0)
    throw std::invalid_argument("controller layout needs 1 + 2 D parameters per active joint (w, A1..AD, phi1..phiD)");
  d_ = static_cast<int>(full_.size() - 1) / (2 * joints);
  if (d_ > kMaxHarmonics) {
    std::ostringstream s;
    s << "controller field 'harmonics' must be between 1 and " << kMaxHarmonics << ", got " << d_;
    throw std::invalid_argument(s.str());
  }
  for (int j = 0; j < static_cast<int>(full_.size()); ++j) {
    const ParameterSpec& p = full_[j];
    auto fail = [&](const std::string& what) {
      throw std::invalid_argument("controller parameter '" + p.name + "': " + what);
    };
    if (p.free) {
      if (!std::isfinite(p.lower) || !std::isfinite(p.upper)) fail("bounds must be finite");
      if (!(p.lower < p.upper)) fail("lower bound must be below upper bound");
      free_index_.push_back(j);
    } else if (!std::isfinite(p.value)) {
      fail("fixed value must be finite");
    }
  }
  const ParameterSpec& w = full_[0];
  if (w.free ? !(w.lower > 0) : !(w.value > 0))
    throw std::invalid_argument("controller parameter 'w': must be > 0 (tf = 2 pi / w)");
  if (free_index_.empty()) throw std::invalid_argument("controller layout has no free parameter");
}

std::vector<std::string> ControllerLayout::free_names() const {
  std::vector<std::string> names;
  for (int j : free_index_) names.push_back(full_[j].name);
  return names;
}

std::vector<double> ControllerLayout::free_periods() const {
  std::vector<double> periods;
  for (int j : free_index_) periods.push_back(j >= 1 && (j - 1) % (2 * d_) >= d_ ? 2 * std::numbers::pi : 0.0);
  return periods;
}

Bounds ControllerLayout::bounds() const {
  Bounds b;
  for (int j : free_index_) {
    b.lower.push_back(full_[j].lower);
    b.upper.push_back(full_[j].upper);
  }
  return b;
}

std::vector<double> ControllerLayout::midpoint() const {
  std::vector<double> m;
  for (int j : free_index_) m.push_back(0.5 * (full_[j].lower + full_[j].upper));
  return m;
}

std::vector<double> ControllerLayout::FullValues(std::span<const double> theta) const {
  if (static_cast<int>(theta.size()) != num_free())
    throw std::invalid_argument("theta has " + std::to_string(theta.size()) + " values, the layout has " +
                                std::to_string(num_free()) + " free parameters");
  std::vector<double> out(full_.size());
  int k = 0;
  for (size_t j = 0; j < full_.size(); ++j) out[j] = full_[j].free ? theta[k++] : full_[j].value;
  return out;
}

std::vector<double> ControllerLayout::ThetaFromFull(std::span<const double> full) const {
  if (full.size() != full_.size())
    throw std::invalid_argument("expected " + std::to_string(full_.size()) + " harmonic parameters");
  std::vector<double> theta;
  for (size_t j = 0; j < full_.size(); ++j) {
    if (full_[j].free) {
      theta.push_back(full[j]);
    } else if (full[j] != full_[j].value) {
      std::ostringstream s;
      s << "parameter '" << full_[j].name << "' is fixed at " << full_[j].value << " by the case, got " << full[j];
      throw std::invalid_argument(s.str());
    }
  }
  return theta;
}

}  // namespace pendubench
