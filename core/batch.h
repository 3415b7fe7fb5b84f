// SIMD-batched two-link and n-link rollouts: one point per lane, the lane width chosen at run time from what
// the CPU offers (AVX-512: 8 doubles, AVX2: 4), the build itself portable. Each lane's terminal state
// equals the scalar Rollout<DefaultScheme>'s (see core/batch_lanes.h for why), so results do not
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

// x(tf) of each h[i] from x0 by Rollout<DefaultScheme> on grid (built for DefaultScheme), out.size()
// == h.size(), all h with grid.harmonics() harmonics. Throws std::invalid_argument on a size
// mismatch, another grid, or a path this CPU cannot run.
void BatchTerminalStates(SimdPath path, const PendubotModel& model, const TimeGrid& grid,
                         std::span<const Harmonics<double>> h, const State<double>& x0, std::span<State<double>> out);

// The same for an n-link chain (N = 2..kMaxLinks): x(tf) of each h[i] from x0 by
// ChainRolloutSteps<DefaultScheme> over all of grid's steps, each lane equal to the scalar rollout.
// SIMD paths only: the scalar path is the chain's own Fitness point by point (core/chain_problem.cc
// holds that instantiation). Throws std::invalid_argument on a size mismatch, kScalar, or a path
// this CPU cannot run.
template <int N>
void BatchChainTerminalStates(SimdPath path, const ChainModel<N>& model, const TimeGrid& grid,
                              std::span<const JointHarmonics<double>> h, const ChainState<double, N>& x0,
                              std::span<ChainState<double, N>> out);

}  // namespace pendubench
