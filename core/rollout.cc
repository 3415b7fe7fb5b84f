#include "core/rollout.h"

#include <stdexcept>

namespace pendubench {

TimeGrid::TimeGrid(int steps, int harmonics) : steps_(steps), d_(harmonics) {
  if (steps < 1) throw std::invalid_argument("integrator steps must be >= 1");
  if (harmonics < 1 || harmonics > kMaxHarmonics) throw std::invalid_argument("harmonics out of range");
  table_.resize(static_cast<size_t>(2 * steps + 1) * 2 * d_);
  for (int k = 0; k <= 2 * steps; ++k) {
    double* r = table_.data() + static_cast<size_t>(k) * 2 * d_;
    for (int i = 1; i <= d_; ++i) {
      // Reduce i k modulo 2N first so the argument stays small and the table exactly periodic.
      const long m = (static_cast<long>(i) * k) % (2L * steps);
      const double th = M_PI * static_cast<double>(m) / steps;
      r[i - 1] = std::sin(th);
      r[d_ + i - 1] = std::cos(th);
    }
  }
}

}  // namespace pendubench
