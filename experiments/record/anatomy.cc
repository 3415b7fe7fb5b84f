#include "experiments/record/anatomy.h"

#include <algorithm>
#include <cmath>

namespace pendubench {

namespace {
constexpr double kOnBound = 1e-6;         // of the box width
constexpr double kBasinW = 1e-3;          // of the box width, above w's lower bound
constexpr double kBasinAmplitude = 0.05;  // of the amplitude's bound
}  // namespace

std::string EndedAt(const ControllerLayout& layout, std::span<const double> theta, bool success, bool error) {
  if (error) return "error";
  if (success || theta.size() != static_cast<size_t>(layout.num_free())) return "";
  const std::vector<ParameterSpec>& params = layout.parameters();
  const std::vector<int>& pos = layout.free_positions();
  bool w_low = false, amplitudes_small = true;
  std::string on_bound;
  for (size_t k = 0; k < theta.size(); ++k) {
    const ParameterSpec& p = params[pos[k]];
    const double width = p.upper - p.lower, v = theta[k];
    if (p.name == "w") w_low = v - p.lower <= kBasinW * width;
    if (p.name.rfind("A", 0) == 0)
      amplitudes_small =
          amplitudes_small && std::abs(v) <= kBasinAmplitude * std::max(std::abs(p.lower), std::abs(p.upper));
    if (v - p.lower <= kOnBound * width || p.upper - v <= kOnBound * width)
      on_bound += (on_bound.empty() ? "" : "+") + p.name;
  }
  if (w_low && amplitudes_small) return "low_energy_basin";
  if (!on_bound.empty()) return "bound:" + on_bound;
  return "elsewhere";
}

}  // namespace pendubench
