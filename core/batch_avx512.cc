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

// The tangent lanes (K batches of directions per pass), for the (N, K) core/batch.cc dispatches to.
template <int N, int K>
bool TangentStatesAvx512(const ChainModel<N>& model, const TimeGrid& grid, const JointHarmonics<Seeded>& h,
                         const ChainState<Seeded, N>& x0, int directions, int step_begin, int step_end,
                         ChainState<double, N>* x, std::span<double> dx) {
  return TangentStatesLanes<xsimd::avx512f, N, K>(model, grid, h, x0, directions, step_begin, step_end, x, dx);
}

#define PENDUBENCH_TANGENT(N, K)                                                                                \
  template bool TangentStatesAvx512<N, K>(const ChainModel<N>&, const TimeGrid&, const JointHarmonics<Seeded>&, \
                                          const ChainState<Seeded, N>&, int, int, int, ChainState<double, N>*,  \
                                          std::span<double>);
PENDUBENCH_TANGENT(2, 1)
PENDUBENCH_TANGENT(2, 2)
PENDUBENCH_TANGENT(3, 1)
PENDUBENCH_TANGENT(4, 1)
PENDUBENCH_TANGENT(5, 1)
PENDUBENCH_TANGENT(6, 1)
#undef PENDUBENCH_TANGENT

}  // namespace pendubench
