#include "optimizers/multiple_shooting.h"

#include <algorithm>
#include <cmath>

namespace pendubench {

MultipleShooting::MultipleShooting(Objective& objective, int segments)
    : objective_(objective), box_(objective.bounds()), n_(objective.dimension()) {
  const ShootingSegments& shooting = *objective.problem().segments();
  s_ = shooting.state_size();
  k_ = segments;
  nz_ = n_ + s_ * (k_ - 1);
  initial_ = shooting.initial_state();
  target_ = shooting.target_state();
  terminal_rows_ = shooting.terminal_rows();
  for (int k = 0; k <= k_; ++k) begin_.push_back(static_cast<int>(static_cast<long>(shooting.steps()) * k / k_));
  m_ = s_ * (k_ - 1) + static_cast<int>(terminal_rows_.size());
  ForEachEntry(false, [&](int, int, double) { ++nnz_; });
  const std::vector<double> periods = objective.problem().periods();
  for (int j = 0; j < n_; ++j) {
    const double p = periods[j];
    period_.push_back(p > 0 && box_.upper[j] - box_.lower[j] >= p * (1 - 1e-12) ? p : 0.0);
  }
}

bool MultipleShooting::Initialise(std::span<const double> theta, std::vector<double>* z0) {
  std::vector<double> ends(static_cast<size_t>(k_) * s_);
  const bool ok = objective_.ChainSegments(theta, begin_, ends);
  z0->assign(theta.begin(), theta.end());
  z0->insert(z0->end(), ends.begin(), ends.begin() + static_cast<long>(s_) * (k_ - 1));
  return ok;
}

bool MultipleShooting::At(std::span<const double> raw, bool jacobian) {
  std::vector<double> z = Theta(raw);
  z.insert(z.end(), raw.begin() + n_, raw.end());
  if (z != z_) {
    z_ = std::move(z);
    have_g_ = have_jac_ = checked_ = false;
  }
  if (have_jac_ || (have_g_ && !jacobian)) return ok_;
  if (objective_.Stop()) {
    refused_ = true;
    return false;
  }
  const std::span<const double> theta(z_.data(), n_);
  // Segment k starts from the initial state (k = 0) or from s_k.
  std::vector<double> starts(initial_);
  starts.insert(starts.end(), z_.begin() + n_, z_.end());
  ends_.assign(static_cast<size_t>(k_) * s_, 0.0);
  if (jacobian) jac_.assign(static_cast<size_t>(k_) * s_ * (n_ + s_), 0.0);
  ok_ = objective_.Segments(theta, starts, begin_, ends_, jacobian ? std::span<double>(jac_) : std::span<double>());
  have_g_ = true;
  have_jac_ = jacobian;
  if (!ok_) return false;
  g_.assign(m_, 0.0);
  for (int k = 0; k < k_; ++k) {
    const double* e = &ends_[static_cast<size_t>(k) * s_];
    if (k + 1 < k_) {
      for (int i = 0; i < s_; ++i) g_[s_ * k + i] = e[i] - z_[n_ + s_ * k + i];
    } else {
      for (size_t t = 0; t < terminal_rows_.size(); ++t)
        g_[s_ * k + t] = e[terminal_rows_[t]] - target_[terminal_rows_[t]];
    }
  }
  double violation = 0;
  for (double v : g_) violation = std::max(violation, std::abs(v));
  ok_ = std::isfinite(violation);
  // Near feasibility: the true single-shooting point, so the Objective records it (and the eps0
  // target can stop the solve). Once per point.
  if (ok_ && violation < kFeasibleCheck && !checked_ && !objective_.Stop()) {
    checked_ = true;
    objective_.Evaluate(theta);
  }
  return ok_;
}

void MultipleShooting::DenseJacobian(std::span<double> out) const {
  std::fill(out.begin(), out.end(), 0.0);
  ForEachEntry(true, [&](int row, int column, double value) { out[static_cast<size_t>(row) * nz_ + column] = value; });
}

std::vector<double> MultipleShooting::Theta(std::span<const double> z) const {
  std::vector<double> theta(z.begin(), z.begin() + n_);
  for (int j = 0; j < n_; ++j) {
    const bool outside = theta[j] < box_.lower[j] || theta[j] > box_.upper[j];
    if (period_[j] > 0 && outside && std::isfinite(theta[j])) {  // inside the box: untouched
      theta[j] = box_.lower[j] + std::fmod(theta[j] - box_.lower[j], period_[j]);
      if (theta[j] < box_.lower[j]) theta[j] += period_[j];
    }
    theta[j] = std::clamp(theta[j], box_.lower[j], box_.upper[j]);
  }
  return theta;
}

}  // namespace pendubench
