#include "core/problem.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <type_traits>

namespace pendubench {

double TerminalReport::max_angle_error() const {
  double m = 0;
  for (double e : err_q) m = std::max(m, std::abs(e));
  return m;
}
double TerminalReport::max_speed() const {
  double m = 0;
  for (double v : dq) m = std::max(m, std::abs(v));
  return m;
}

SteeringProblem::SteeringProblem(Case c) : case_(std::move(c)), impl_(MakeChainSteering(case_)) {}

int SteeringProblem::batch_lanes() const { return SimdLanes(BestSimdPath()); }

void SteeringProblem::FitnessBatch(std::span<const std::vector<double>> thetas, std::span<double> ft) const {
  FitnessBatch(thetas, ft, BestSimdPath());
}

void SteeringProblem::FitnessBatch(std::span<const std::vector<double>> thetas, std::span<double> ft,
                                   SimdPath path) const {
  if (thetas.size() != ft.size()) return Problem::FitnessBatch(thetas, ft);
  impl_->FitnessBatch(thetas, ft, path);
}

ReferenceOptions SteeringProblem::reference_options() const {
  ReferenceOptions o;
  o.rtol = case_.integrator.rtol;
  o.atol = case_.integrator.atol;
  return o;
}

TerminalReport SteeringProblem::Verify(std::span<const double> theta) const {
  TerminalReport rep = Verify(theta, reference_options());
  if (!rep.ok) return rep;
  ReferenceOptions check = reference_options();
  check.method = ReferenceMethod::kAdams;
  const TerminalReport second = Verify(theta, check);
  rep.ft_check = second.ok ? second.ft : kFailureFitness;
  return rep;
}

// --- Closed forms -----------------------------------------------------------------------------------

double SteeringProblem::Effort(std::span<const double> theta, std::span<double> gradient) const {
  const std::vector<double> full = layout().FullValues(theta);
  const int d = layout().harmonics();
  const std::vector<int>& free = layout().free_positions();
  const double w = full[0];
  // Amplitudes sit at 1 + 2 d s + i for series s, harmonic i (one series for the two-link model).
  auto is_amplitude = [d](int p) { return p > 0 && (p - 1) % (2 * d) < d; };
  double sum_a2 = 0;
  for (int p = 1; p < static_cast<int>(full.size()); ++p)
    if (is_amplitude(p)) sum_a2 += full[p] * full[p];
  std::fill(gradient.begin(), gradient.end(), 0.0);
  for (size_t j = 0; j < free.size() && !gradient.empty(); ++j) {
    const int p = free[j];
    if (p == 0)
      gradient[j] = -M_PI * sum_a2 / (w * w);
    else if (is_amplitude(p))
      gradient[j] = 2 * M_PI * full[p] / w;
  }
  return M_PI * sum_a2 / w;
}

double SteeringProblem::Duration(std::span<const double> theta, std::span<double> gradient) const {
  const std::vector<double> full = layout().FullValues(theta);
  const std::vector<int>& free = layout().free_positions();
  std::fill(gradient.begin(), gradient.end(), 0.0);
  for (size_t j = 0; j < free.size() && !gradient.empty(); ++j)
    if (free[j] == 0) gradient[j] = -2 * M_PI / (full[0] * full[0]);
  return 2 * M_PI / full[0];
}

}  // namespace pendubench
