// The avx512 lanes of core/batch.h; this file alone is compiled with the avx512 flags (CMakeLists.txt).
#include "core/batch_lanes.h"

namespace pendubench {

void TerminalStatesAvx512(const PendubotModel& model, const TimeGrid& grid, std::span<const Harmonics<double>> h,
                          const State<double>& x0, std::span<State<double>> out) {
  TerminalStatesLanes<xsimd::avx512f>(model, grid, h, x0, out);
}

}  // namespace pendubench
