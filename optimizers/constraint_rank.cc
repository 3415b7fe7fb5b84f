#include "optimizers/constraint_rank.h"

#include <algorithm>
#include <cmath>

namespace pendubench {

std::vector<int> IndependentRows(const std::vector<double>& a, int m, int n, double tol) {
  double largest = 0;
  for (int i = 0; i < m; ++i) {
    double s = 0;
    for (int j = 0; j < n; ++j) s += a[i * n + j] * a[i * n + j];
    largest = std::max(largest, std::sqrt(s));
  }
  std::vector<int> kept;
  std::vector<std::vector<double>> basis;
  for (int i = 0; i < m; ++i) {
    std::vector<double> v(a.begin() + static_cast<long>(i) * n, a.begin() + static_cast<long>(i + 1) * n);
    for (const auto& q : basis) {
      double d = 0;
      for (int j = 0; j < n; ++j) d += v[j] * q[j];
      for (int j = 0; j < n; ++j) v[j] -= d * q[j];
    }
    double norm = 0;
    for (double vj : v) norm += vj * vj;
    norm = std::sqrt(norm);
    if (norm > tol * largest && norm > 0) {
      for (double& vj : v) vj /= norm;
      basis.push_back(std::move(v));
      kept.push_back(i);
    }
  }
  return kept;
}

std::vector<int> KeptConstraints(Objective& objective, std::span<const double> start, double rank_tol,
                                 std::string* note) {
  const int m = objective.problem().num_constraints(), n = objective.dimension();
  std::vector<int> kept(m);
  for (int i = 0; i < m; ++i) kept[i] = i;
  if (rank_tol <= 0 || m <= 1) return kept;
  std::vector<double> c(m), jacobian(static_cast<size_t>(m) * n);
  const bool ok = objective.ConstraintJacobian(start, c, jacobian) &&
                  std::all_of(jacobian.begin(), jacobian.end(), [](double v) { return std::isfinite(v); });
  if (ok) kept = IndependentRows(jacobian, m, n, rank_tol);
  const std::vector<int> structural = objective.problem().independent_constraints();
  if (kept.size() < structural.size()) {
    *note = "constraint rank " + std::to_string(kept.size()) + " at the start (degenerate): kept the " +
            std::to_string(structural.size()) + " structurally independent constraints";
    kept = structural;
  }
  return kept;
}

}  // namespace pendubench
