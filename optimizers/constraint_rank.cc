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

}  // namespace pendubench
