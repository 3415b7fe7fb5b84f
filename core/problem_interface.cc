#include "core/problem_interface.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <stdexcept>

namespace pendubench {

Verdict Judge(double ft, double ft_check, double threshold) {
  const bool first = ft <= threshold;
  const bool check = std::isnan(ft_check) ? first : ft_check <= threshold;
  if (first && check) return Verdict::kSuccess;
  return first != check ? Verdict::kMarginal : Verdict::kFailure;
}

Verdict Judge(const TerminalReport& report, double threshold) {
  if (!report.ok) return Verdict::kFailure;
  return Judge(report.ft, report.ft_check, threshold);
}

const char* ToString(Verdict v) {
  switch (v) {
    case Verdict::kSuccess: return "success";
    case Verdict::kMarginal: return "marginal";
    case Verdict::kFailure: return "failure";
  }
  return "?";
}

std::vector<std::string> Problem::parameter_names() const {
  std::vector<std::string> names;
  for (int j = 1; j <= num_parameters(); ++j) names.push_back("x" + std::to_string(j));
  return names;
}

std::vector<double> Problem::periods() const { return std::vector<double>(num_parameters(), 0.0); }

std::vector<int> Problem::independent_constraints() const {
  std::vector<int> rows;
  for (int i = 0; i < num_constraints(); ++i) rows.push_back(i);
  return rows;
}

double Problem::Effort(std::span<const double>, std::span<double>) const {
  throw std::logic_error("this problem has no closed-form control effort");
}

double Problem::Duration(std::span<const double>, std::span<double>) const {
  throw std::logic_error("this problem has no closed-form duration");
}

void Problem::FitnessBatch(std::span<const std::vector<double>> thetas, std::span<double> ft) const {
  if (ft.size() != thetas.size()) throw std::invalid_argument("Problem::FitnessBatch: ft and thetas differ in size");
  for (size_t i = 0; i < thetas.size(); ++i) ft[i] = Fitness(thetas[i]);
}

void Problem::ConstraintsBatch(std::span<const std::vector<double>> thetas, std::span<double> c,
                               std::span<double> ft) const {
  const size_t m = static_cast<size_t>(num_constraints());
  if (ft.size() != thetas.size() || c.size() != m * thetas.size())
    throw std::invalid_argument("Problem::ConstraintsBatch: one ft and num_constraints() c per point");
  for (size_t i = 0; i < thetas.size(); ++i) {
    const std::span<double> ci = c.subspan(i * m, m);
    if (!Constraints(thetas[i], ci, &ft[i])) {
      ft[i] = kFailureFitness;
      std::fill(ci.begin(), ci.end(), std::numeric_limits<double>::quiet_NaN());
    }
  }
}

}  // namespace pendubench
