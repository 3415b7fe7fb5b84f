#include "core/problem_interface.h"

#include <stdexcept>

namespace pendubench {

std::vector<std::string> Problem::parameter_names() const {
  std::vector<std::string> names;
  for (int j = 1; j <= num_parameters(); ++j) names.push_back("x" + std::to_string(j));
  return names;
}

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

}  // namespace pendubench
