#include "core/tangent.h"

#include <ceres/jet.h>

#include <algorithm>
#include <cmath>

namespace pendubench {
namespace {

// One named no-op visitor, so every caller of a width shares one instantiation of RolloutSteps.
struct NoVisit {
  template <typename T>
  void operator()(int, const T&, const State<T>&, const T&) const {}
};

// One pass: the directions [first, first + count) of (theta[, start]) seeded into a Jet of width K;
// fills those columns of the 4 x dirs Jacobian and, on the first pass, the end state.
template <int K>
bool TangentPass(const PendubotModel& model, const TimeGrid& grid, const ControllerLayout& layout,
                 std::span<const double> theta, const State<double>& start, int step_begin, int step_end, int first,
                 int count, int dirs, State<double>* end, std::span<double> jacobian) {
  using J = ceres::Jet<double, K>;
  const int n = static_cast<int>(theta.size());
  auto seeded = [&](double value, int direction) {
    const int slot = direction - first;
    return slot >= 0 && slot < count ? J(value, slot) : J(value);
  };
  J th[2 * kMaxHarmonics + 1];
  for (int j = 0; j < n; ++j) th[j] = seeded(theta[j], j);
  const State<J> x0{seeded(start.q1, n), seeded(start.q2, n + 1), seeded(start.dq1, n + 2), seeded(start.dq2, n + 3)};
  const State<J> x = RolloutSteps<DefaultScheme>(model, grid, layout.Expand(th), x0, step_begin, step_end, NoVisit{});
  const J* rows[4] = {&x.q1, &x.q2, &x.dq1, &x.dq2};
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(rows[i]->a) || !rows[i]->v.allFinite()) return false;
    for (int j = 0; j < count; ++j) jacobian[static_cast<size_t>(i) * dirs + first + j] = rows[i]->v[j];
  }
  *end = {x.q1.a, x.q2.a, x.dq1.a, x.dq2.a};
  return true;
}

}  // namespace

bool TangentRollout(const PendubotModel& model, const TimeGrid& grid, const ControllerLayout& layout,
                    std::span<const double> theta, const State<double>& start, bool with_start, int step_begin,
                    int step_end, State<double>* end, std::span<double> jacobian) {
  const int dirs = static_cast<int>(theta.size()) + (with_start ? 4 : 0);
  constexpr int kNarrow = kTangentWidths[0], kWide = kTangentWidths[1];
  if (dirs <= kNarrow)
    return TangentPass<kNarrow>(model, grid, layout, theta, start, step_begin, step_end, 0, dirs, dirs, end, jacobian);
  for (int first = 0; first < dirs; first += kWide)
    if (!TangentPass<kWide>(model, grid, layout, theta, start, step_begin, step_end, first,
                            std::min(kWide, dirs - first), dirs, end, jacobian))
      return false;
  return true;
}

}  // namespace pendubench
