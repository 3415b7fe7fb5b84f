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

// A number of a tangent rollout's input and the direction it is seeded with (-1: none, a constant).
// ControllerLayout::ExpandJoints<Seeded> maps theta's seeds to the series as it maps Jets.
struct Seeded {
  double value = 0;
  int direction = -1;
  Seeded() = default;
  Seeded(double v) : value(v) {}  // NOLINT: a fixed parameter, as T(value) makes it
  Seeded(double v, int d) : value(v), direction(d) {}
};

// The tangent rollout in SIMD lanes: the state after grid steps [step_begin, step_end) of
// ChainRolloutSteps<DefaultScheme> from x0 under h, and its derivatives with respect to the
// `directions` seeded inputs (2N x directions row-major in dx), one direction per lane in passes of
// the path's width. Each derivative and the state equal those of the ceres::Jet rollout with the
// same seeds to the bit (core/batch_lanes.h says why). False when a pass meets a non-finite value
// or derivative. SIMD paths only; throws std::invalid_argument on kScalar, a path this CPU cannot
// run, a grid of another scheme or a dx of the wrong size.
template <int N>
bool BatchTangentStates(SimdPath path, const ChainModel<N>& model, const TimeGrid& grid,
                        const JointHarmonics<Seeded>& h, const ChainState<Seeded, N>& x0, int directions,
                        int step_begin, int step_end, ChainState<double, N>* x, std::span<double> dx);

}  // namespace pendubench
