// The statistics of a report: success rates with Wilson intervals, expected running time (the COCO
// definition) with a bootstrap interval, quartiles, fixed-target ECDFs, Dolan-More performance
// profiles, More-Wild data profiles, and rank-sum tests with Holm's correction. Pure functions
// on plain vectors, so each can be checked against a hand-computed fixture.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

namespace pendubench {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

struct Interval {
  double lo = 0, hi = 0;
};

// 95% Wilson score interval for `successes` of `n` (z = 1.959964). n = 0: [0, 1].
Interval WilsonInterval(int successes, int n, double z = 1.959963984540054);

// Expected running time (COCO): the cost every run spent until it succeeded or ended, summed,
// over the number of successes. kInf without a success.
double Ert(const std::vector<double>& cost, const std::vector<bool>& success);
// Percentile bootstrap (2.5%, 97.5%) of Ert over runs resampled with replacement; `draws`
// resamples from mt19937_64(seed), indices from raw bits. An infinite ERT sorts last.
Interval BootstrapErt(const std::vector<double>& cost, const std::vector<bool>& success, int draws, uint64_t seed);

struct Quartiles {
  double q1 = 0, median = 0, q3 = 0;
  double min = 0, max = 0;
  int n = 0;  // finite values used
};
// Linear interpolation between order statistics (type 7); non-finite values are left out.
Quartiles ComputeQuartiles(std::vector<double> values);

// One step function: at x[i] the value is y[i] (right-continuous).
struct Curve {
  std::vector<double> x, y;
};

// Dolan-More performance profile. t[p][s] is solver s's measure on problem p (kInf: not solved).
// rho_s(tau) = fraction of problems with t[p][s] <= tau min_s t[p][s]; returned at every ratio
// that occurs (tau >= 1), one Curve per solver. Problems no solver solved count as failures.
std::vector<Curve> PerformanceProfiles(const std::vector<std::vector<double>>& t);

// More-Wild data profile: d_s(alpha) = fraction of problems solved within alpha (n_p + 1) cost,
// with cost[p][s] the cost to solve (kInf: not solved) and n[p] the dimension; at each breakpoint.
std::vector<Curve> DataProfiles(const std::vector<std::vector<double>>& cost, const std::vector<int>& dimension);

// Runtime ECDF over (run, target) pairs: hit[k] is the cost at which pair k first reached its
// target (kInf: never); the fraction with hit <= grid[i] for each grid point.
std::vector<double> Ecdf(const std::vector<double>& hit, const std::vector<double>& grid);

struct RankSum {
  double u = 0;  // Mann-Whitney U of the first sample
  double z = 0;  // normal approximation with tie correction, no continuity correction
  double p = 1;  // two-sided
};
// Wilcoxon rank-sum / Mann-Whitney U test; non-finite values rank as +inf (worst).
RankSum MannWhitney(const std::vector<double>& a, const std::vector<double>& b);
// Holm's step-down adjusted p values, in the input order.
std::vector<double> HolmAdjust(const std::vector<double>& p);

// n points log-spaced from lo to hi (both > 0), ascending.
std::vector<double> LogGrid(double lo, double hi, int n);

}  // namespace pendubench
