// SIMD-batched rollouts of every chain size: one point per lane, the lane width chosen at run time from what
// the CPU offers (AVX-512: 8 doubles, AVX2: 4), the build itself portable. Each lane's terminal state
// equals the scalar ChainRolloutSteps<DefaultScheme>'s (see core/batch_lanes.h for why), so results do not
// depend on the path, the batch width or how points are grouped.
#pragma once

#include <span>

#include "core/fourier.h"
#include "core/model.h"
#include "core/rollout.h"

namespace pendubench {

enum class SimdPath { kScalar, kAvx2, kAvx512 };
const char* ToString(SimdPath path);

// True when this CPU (and this build) can run the path; kScalar always.
bool SimdPathSupported(SimdPath path);
// The widest supported path; PENDUBENCH_SIMD=scalar|avx2|avx512 in the environment narrows it.
SimdPath BestSimdPath();
// Points per batch: 1, 4 or 8.
int SimdLanes(SimdPath path);

// The series a point that fails its problem's CheckTheta rides in a lane with: `harmonics` zero
// amplitudes at w = 1, so the lane computes something harmless while its neighbours count.
inline Harmonics<double> IdleSeries(int harmonics) {
  Harmonics<double> h{};
  h.d = harmonics;
  h.w = 1.0;
  return h;
}

// x(tf) of each h[i] from x0 by ChainRolloutSteps<DefaultScheme> over all of grid's steps (N =
// 2..kMaxLinks; the Pendubot is N = 2), each lane equal to the scalar rollout. SIMD paths only: the
// scalar path is the problem's own Fitness point by point (core/chain_problem.cc). Throws
// std::invalid_argument on a size mismatch, kScalar, or a path this CPU cannot run.
template <int N>
void BatchTerminalStates(SimdPath path, const ChainModel<N>& model, const TimeGrid& grid,
                         std::span<const JointHarmonics<double>> h, const ChainState<double, N>& x0,
                         std::span<ChainState<double, N>> out);

}  // namespace pendubench
