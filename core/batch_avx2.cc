// The avx2 lanes of core/batch.h; this file alone is compiled with the avx2 flags (CMakeLists.txt).
#include "core/batch_lanes.h"

namespace pendubench {

void TerminalStatesAvx2(const PendubotModel& model, const TimeGrid& grid, std::span<const Harmonics<double>> h,
                        const State<double>& x0, std::span<State<double>> out) {
  TerminalStatesLanes<xsimd::fma3<xsimd::avx2>>(model, grid, h, x0, out);
}

}  // namespace pendubench
