#include "experiments/analysis/statistics.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

namespace pendubench {

Interval WilsonInterval(int successes, int n, double z) {
  if (n <= 0) return {0, 1};
  const double p = static_cast<double>(successes) / n, z2 = z * z;
  const double denom = 1 + z2 / n;
  const double centre = (p + z2 / (2.0 * n)) / denom;
  const double half = z / denom * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double Ert(const std::vector<double>& cost, const std::vector<bool>& success) {
  double sum = 0;
  int s = 0;
  for (size_t i = 0; i < cost.size(); ++i) {
    sum += cost[i];
    s += success[i];
  }
  return s > 0 ? sum / s : kInf;
}

Interval BootstrapErt(const std::vector<double>& cost, const std::vector<bool>& success, int draws, uint64_t seed) {
  const size_t n = cost.size();
  if (n == 0) return {kInf, kInf};
  std::mt19937_64 rng(seed);
  std::vector<double> erts(draws);
  std::vector<double> c(n);
  std::vector<bool> s(n);
  for (int d = 0; d < draws; ++d) {
    for (size_t i = 0; i < n; ++i) {
      const size_t k = static_cast<size_t>(rng() % n);  // bias below 1e-16 for our n
      c[i] = cost[k];
      s[i] = success[k];
    }
    erts[d] = Ert(c, s);
  }
  std::sort(erts.begin(), erts.end());
  auto pick = [&](double q) {
    const double pos = q * (draws - 1);
    const size_t lo = static_cast<size_t>(std::floor(pos)), hi = static_cast<size_t>(std::ceil(pos));
    if (std::isinf(erts[hi]) || std::isinf(erts[lo])) return erts[hi];
    return erts[lo] + (pos - lo) * (erts[hi] - erts[lo]);
  };
  return {pick(0.025), pick(0.975)};
}

Quartiles ComputeQuartiles(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  Quartiles q;
  q.n = static_cast<int>(v.size());
  if (v.empty()) {
    q.q1 = q.median = q.q3 = q.min = q.max = std::nan("");
    return q;
  }
  std::sort(v.begin(), v.end());
  q.min = v.front();
  q.max = v.back();
  auto at = [&](double p) {
    const double pos = p * (v.size() - 1);
    const size_t lo = static_cast<size_t>(std::floor(pos));
    const size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - lo) * (v[hi] - v[lo]);
  };
  q.q1 = at(0.25);
  q.median = at(0.5);
  q.q3 = at(0.75);
  return q;
}

namespace {

// The fraction of `values` <= each breakpoint, at the sorted distinct finite values.
Curve StepCurve(std::vector<double> values, size_t total) {
  Curve c;
  std::sort(values.begin(), values.end());
  for (size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) break;
    if (i + 1 < values.size() && values[i + 1] == values[i]) continue;
    c.x.push_back(values[i]);
    c.y.push_back(static_cast<double>(i + 1) / total);
  }
  return c;
}

}  // namespace

std::vector<Curve> PerformanceProfiles(const std::vector<std::vector<double>>& t) {
  const size_t problems = t.size(), solvers = problems ? t[0].size() : 0;
  std::vector<Curve> out(solvers);
  if (problems == 0) return out;
  std::vector<std::vector<double>> ratios(solvers);
  for (const auto& row : t) {
    double best = kInf;
    for (double v : row) best = std::min(best, v);
    for (size_t s = 0; s < solvers; ++s)
      ratios[s].push_back(std::isfinite(best) && std::isfinite(row[s]) && best > 0 ? row[s] / best
                          : std::isfinite(row[s]) && best == 0 && row[s] == 0      ? 1.0
                                                                                   : kInf);
  }
  for (size_t s = 0; s < solvers; ++s) out[s] = StepCurve(ratios[s], problems);
  return out;
}

std::vector<Curve> DataProfiles(const std::vector<std::vector<double>>& cost, const std::vector<int>& dimension) {
  const size_t problems = cost.size(), solvers = problems ? cost[0].size() : 0;
  std::vector<Curve> out(solvers);
  for (size_t s = 0; s < solvers; ++s) {
    std::vector<double> alpha;
    for (size_t p = 0; p < problems; ++p) alpha.push_back(cost[p][s] / (dimension[p] + 1.0));
    out[s] = StepCurve(alpha, problems);
  }
  return out;
}

std::vector<double> Ecdf(const std::vector<double>& hit, const std::vector<double>& grid) {
  std::vector<double> sorted = hit;
  std::sort(sorted.begin(), sorted.end());
  std::vector<double> y;
  for (double g : grid) {
    const size_t k = std::upper_bound(sorted.begin(), sorted.end(), g) - sorted.begin();
    y.push_back(hit.empty() ? 0.0 : static_cast<double>(k) / hit.size());
  }
  return y;
}

RankSum MannWhitney(const std::vector<double>& a, const std::vector<double>& b) {
  RankSum r;
  const size_t n1 = a.size(), n2 = b.size(), n = n1 + n2;
  if (n1 == 0 || n2 == 0) return r;
  std::vector<std::pair<double, int>> all;
  for (double x : a) all.push_back({std::isfinite(x) ? x : kInf, 0});
  for (double x : b) all.push_back({std::isfinite(x) ? x : kInf, 1});
  std::sort(all.begin(), all.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  double rank_sum_a = 0, ties = 0;
  for (size_t i = 0; i < n;) {
    size_t j = i;
    while (j < n && (all[j].first == all[i].first)) ++j;
    const double rank = (i + 1 + j) / 2.0;  // mid-rank of positions i+1..j
    const double t = static_cast<double>(j - i);
    ties += t * t * t - t;
    for (size_t k = i; k < j; ++k)
      if (all[k].second == 0) rank_sum_a += rank;
    i = j;
  }
  r.u = rank_sum_a - n1 * (n1 + 1) / 2.0;
  const double mean = n1 * n2 / 2.0;
  const double var = n1 * n2 / 12.0 * ((n + 1) - ties / (static_cast<double>(n) * (n - 1)));
  if (var <= 0) return r;  // every value tied
  r.z = (r.u - mean) / std::sqrt(var);
  r.p = std::min(1.0, std::erfc(std::abs(r.z) / std::sqrt(2.0)));
  return r;
}

std::vector<double> HolmAdjust(const std::vector<double>& p) {
  const size_t m = p.size();
  std::vector<size_t> order(m);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t i, size_t j) { return p[i] < p[j]; });
  std::vector<double> adj(m);
  double running = 0;
  for (size_t k = 0; k < m; ++k) {
    running = std::max(running, std::min(1.0, (m - k) * p[order[k]]));
    adj[order[k]] = running;
  }
  return adj;
}

std::vector<double> LogGrid(double lo, double hi, int n) {
  std::vector<double> g;
  if (n <= 1) return {hi};
  const double a = std::log10(lo), b = std::log10(hi);
  for (int i = 0; i < n; ++i) g.push_back(std::pow(10.0, a + (b - a) * i / (n - 1)));
  return g;
}

}  // namespace pendubench
