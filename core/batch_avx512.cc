// The avx512 lanes of core/batch.h (every chain size); this file alone is compiled with the avx512 flags
// (CMakeLists.txt).
#include "core/batch_lanes.h"

namespace pendubench {

template <int N>
void TerminalStatesAvx512(const ChainModel<N>& model, const TimeGrid& grid, std::span<const JointHarmonics<double>> h,
                          const ChainState<double, N>& x0, std::span<ChainState<double, N>> out) {
  TerminalStatesLanes<xsimd::avx512f, N>(model, grid, h, x0, out);
}

template void TerminalStatesAvx512<2>(const ChainModel<2>&, const TimeGrid&, std::span<const JointHarmonics<double>>,
                                      const ChainState<double, 2>&, std::span<ChainState<double, 2>>);
template void TerminalStatesAvx512<3>(const ChainModel<3>&, const TimeGrid&, std::span<const JointHarmonics<double>>,
                                      const ChainState<double, 3>&, std::span<ChainState<double, 3>>);
template void TerminalStatesAvx512<4>(const ChainModel<4>&, const TimeGrid&, std::span<const JointHarmonics<double>>,
                                      const ChainState<double, 4>&, std::span<ChainState<double, 4>>);
template void TerminalStatesAvx512<5>(const ChainModel<5>&, const TimeGrid&, std::span<const JointHarmonics<double>>,
                                      const ChainState<double, 5>&, std::span<ChainState<double, 5>>);
template void TerminalStatesAvx512<6>(const ChainModel<6>&, const TimeGrid&, std::span<const JointHarmonics<double>>,
                                      const ChainState<double, 6>&, std::span<ChainState<double, 6>>);

}  // namespace pendubench
