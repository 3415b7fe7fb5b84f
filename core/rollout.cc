#include "core/rollout.h"

#include <stdexcept>

namespace pendubench {

TimeGrid::TimeGrid(const char* scheme, std::span<const double> nodes, int steps, int harmonics)
    : scheme_(scheme), steps_(steps), d_(harmonics), nodes_(static_cast<int>(nodes.size())) {
  if (steps < 1) throw std::invalid_argument("integrator steps must be >= 1");
  if (harmonics < 1 || harmonics > kMaxHarmonics) throw std::invalid_argument("harmonics out of range");
  table_.resize((static_cast<size_t>(steps) * nodes_ + 1) * 2 * d_);
  for (int j = 0; j <= steps; ++j) {
    for (int k = 0; k < (j < steps ? nodes_ : 1); ++k) {
      double* r = table_.data() + (static_cast<size_t>(j) * nodes_ + k) * 2 * d_;
      for (int i = 1; i <= d_; ++i) {
        // Phase i 2 pi (j + c) / N: reduce i j modulo N first so the argument stays small and the
        // table exactly periodic.
        const long m = (static_cast<long>(i) * j) % steps;
        const double th = 2.0 * M_PI * (static_cast<double>(m) + i * nodes[k]) / steps;
        r[i - 1] = std::sin(th);
        r[d_ + i - 1] = std::cos(th);
      }
    }
  }
}

}  // namespace pendubench
