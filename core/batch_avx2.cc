// The avx2 lanes of core/batch.h (every chain size); this file alone is compiled with the avx2 flags
// (CMakeLists.txt).
#include "core/batch_lanes.h"

namespace pendubench {

template <int N>
void TerminalStatesAvx2(const ChainModel<N>& model, const TimeGrid& grid, std::span<const JointHarmonics<double>> h,
                        const ChainState<double, N>& x0, std::span<ChainState<double, N>> out) {
  TerminalStatesLanes<xsimd::fma3<xsimd::avx2>, N>(model, grid, h, x0, out);
}

template void TerminalStatesAvx2<2>(const ChainModel<2>&, const TimeGrid&, std::span<const JointHarmonics<double>>,
                                    const ChainState<double, 2>&, std::span<ChainState<double, 2>>);
template void TerminalStatesAvx2<3>(const ChainModel<3>&, const TimeGrid&, std::span<const JointHarmonics<double>>,
                                    const ChainState<double, 3>&, std::span<ChainState<double, 3>>);
template void TerminalStatesAvx2<4>(const ChainModel<4>&, const TimeGrid&, std::span<const JointHarmonics<double>>,
                                    const ChainState<double, 4>&, std::span<ChainState<double, 4>>);
template void TerminalStatesAvx2<5>(const ChainModel<5>&, const TimeGrid&, std::span<const JointHarmonics<double>>,
                                    const ChainState<double, 5>&, std::span<ChainState<double, 5>>);
template void TerminalStatesAvx2<6>(const ChainModel<6>&, const TimeGrid&, std::span<const JointHarmonics<double>>,
                                    const ChainState<double, 6>&, std::span<ChainState<double, 6>>);

// The tangent lanes (K batches of directions per pass), for the (N, K) core/batch.cc dispatches to.
template <int N, int K>
bool TangentStatesAvx2(const ChainModel<N>& model, const TimeGrid& grid, const JointHarmonics<Seeded>& h,
                       const ChainState<Seeded, N>& x0, int directions, int step_begin, int step_end,
                       ChainState<double, N>* x, std::span<double> dx) {
  return TangentStatesLanes<xsimd::fma3<xsimd::avx2>, N, K>(model, grid, h, x0, directions, step_begin, step_end, x,
                                                            dx);
}

#define PENDUBENCH_TANGENT(N, K)                                                                              \
  template bool TangentStatesAvx2<N, K>(const ChainModel<N>&, const TimeGrid&, const JointHarmonics<Seeded>&, \
                                        const ChainState<Seeded, N>&, int, int, int, ChainState<double, N>*,  \
                                        std::span<double>);
PENDUBENCH_TANGENT(2, 2)
PENDUBENCH_TANGENT(3, 2)
PENDUBENCH_TANGENT(4, 2)
PENDUBENCH_TANGENT(5, 2)
PENDUBENCH_TANGENT(6, 2)
#undef PENDUBENCH_TANGENT

}  // namespace pendubench
