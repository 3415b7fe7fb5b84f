#include "core/batch.h"

#include <cstdlib>
#include <stdexcept>
#include <string_view>

namespace pendubench {

// Defined in core/batch_avx2.cc and core/batch_avx512.cc (compiled with their own -m flags), for
// N = 2..kMaxLinks.
template <int N>
void TerminalStatesAvx2(const ChainModel<N>& model, const TimeGrid& grid, std::span<const JointHarmonics<double>> h,
                        const ChainState<double, N>& x0, std::span<ChainState<double, N>> out);
template <int N>
void TerminalStatesAvx512(const ChainModel<N>& model, const TimeGrid& grid, std::span<const JointHarmonics<double>> h,
                          const ChainState<double, N>& x0, std::span<ChainState<double, N>> out);

// The tangent lanes at K batches per pass (core/batch_lanes.h), for the K each file instantiates.
template <int N, int K>
bool TangentStatesAvx2(const ChainModel<N>& model, const TimeGrid& grid, const JointHarmonics<Seeded>& h,
                       const ChainState<Seeded, N>& x0, int directions, int step_begin, int step_end,
                       ChainState<double, N>* x, std::span<double> dx);
template <int N, int K>
bool TangentStatesAvx512(const ChainModel<N>& model, const TimeGrid& grid, const JointHarmonics<Seeded>& h,
                         const ChainState<Seeded, N>& x0, int directions, int step_begin, int step_end,
                         ChainState<double, N>* x, std::span<double> dx);

const char* ToString(SimdPath path) {
  switch (path) {
    case SimdPath::kScalar: return "scalar";
    case SimdPath::kAvx2: return "avx2";
    case SimdPath::kAvx512: return "avx512";
  }
  return "?";
}

bool SimdPathSupported(SimdPath path) {
#if defined(PENDUBENCH_HAVE_SIMD_PATHS)
  switch (path) {
    case SimdPath::kScalar: return true;
    case SimdPath::kAvx2: return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case SimdPath::kAvx512: return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("fma");
  }
  return false;
#else
  return path == SimdPath::kScalar;
#endif
}

SimdPath BestSimdPath() {
  static const SimdPath best = [] {
    SimdPath p = SimdPathSupported(SimdPath::kAvx512) ? SimdPath::kAvx512
                 : SimdPathSupported(SimdPath::kAvx2) ? SimdPath::kAvx2
                                                      : SimdPath::kScalar;
    if (const char* env = std::getenv("PENDUBENCH_SIMD")) {
      const std::string_view v(env);
      if (v == "scalar") p = SimdPath::kScalar;
      if (v == "avx2" && p == SimdPath::kAvx512) p = SimdPath::kAvx2;
    }
    return p;
  }();
  return best;
}

int SimdLanes(SimdPath path) {
  switch (path) {
    case SimdPath::kScalar: return 1;
    case SimdPath::kAvx2: return 4;
    case SimdPath::kAvx512: return 8;
  }
  return 1;
}

namespace {

void CheckBatch(const char* who, SimdPath path, const TimeGrid& grid, size_t points, size_t outs) {
  if (outs != points) throw std::invalid_argument(std::string(who) + ": out and h differ in size");
  if (std::string_view(grid.scheme()) != DefaultScheme::kName)
    throw std::invalid_argument(std::string(who) + ": the grid was built for another scheme");
  if (!SimdPathSupported(path))
    throw std::invalid_argument(std::string(who) + ": this CPU or build cannot run the " + ToString(path) + " path");
}

}  // namespace

template <int N>
void BatchTerminalStates(SimdPath path, const ChainModel<N>& model, const TimeGrid& grid,
                         std::span<const JointHarmonics<double>> h, const ChainState<double, N>& x0,
                         std::span<ChainState<double, N>> out) {
  CheckBatch("BatchTerminalStates", path, grid, h.size(), out.size());
  if (path == SimdPath::kScalar)
    throw std::invalid_argument("BatchTerminalStates: the scalar path is the problem's Fitness point by point");
  for (const JointHarmonics<double>& p : h) {
    if (p.joints < 1 || p.joints != h[0].joints)
      throw std::invalid_argument("BatchTerminalStates: the points differ in their number of series");
    for (int s = 0; s < p.joints; ++s)
      if (p.joint[s].d != grid.harmonics())
        throw std::invalid_argument("BatchTerminalStates: harmonic count differs from the grid's");
  }
#if defined(PENDUBENCH_HAVE_SIMD_PATHS)
  if (path == SimdPath::kAvx2) TerminalStatesAvx2<N>(model, grid, h, x0, out);
  if (path == SimdPath::kAvx512) TerminalStatesAvx512<N>(model, grid, h, x0, out);
#else
  (void)model;
  (void)x0;
#endif
}

template <int N>
bool BatchTangentStates(SimdPath path, const ChainModel<N>& model, const TimeGrid& grid,
                        const JointHarmonics<Seeded>& h, const ChainState<Seeded, N>& x0, int directions,
                        int step_begin, int step_end, ChainState<double, N>* x, std::span<double> dx) {
  if (dx.size() != static_cast<size_t>(2 * N) * directions)
    throw std::invalid_argument("BatchTangentStates: dx must be 2 n x directions");
  CheckBatch("BatchTangentStates", path, grid, 0, 0);
  if (path == SimdPath::kScalar)
    throw std::invalid_argument("BatchTangentStates: the scalar path is the problem's Jet rollout");
#if defined(PENDUBENCH_HAVE_SIMD_PATHS)
  // Passes of 8 directions (AVX-512: one batch per number, AVX2: two); on AVX-512 two links take up
  // to 16 in one pass (the paper layout's multiple-shooting segment, 8 + 4 directions, at once).
  // Wider passes were slower where they are not taken: what they save in the value's arithmetic
  // they lose in register spills. Forward mode is exact per direction, so the passes change only
  // the time.
  if (path == SimdPath::kAvx512) {
    if constexpr (N == 2)
      if (directions > 8) return TangentStatesAvx512<N, 2>(model, grid, h, x0, directions, step_begin, step_end, x, dx);
    return TangentStatesAvx512<N, 1>(model, grid, h, x0, directions, step_begin, step_end, x, dx);
  }
  if (path == SimdPath::kAvx2)
    return TangentStatesAvx2<N, 2>(model, grid, h, x0, directions, step_begin, step_end, x, dx);
#else
  (void)model;
  (void)h;
  (void)x0;
  (void)step_begin;
  (void)step_end;
  (void)x;
#endif
  return false;
}

#define PENDUBENCH_BATCH_CHAIN(N)                                                                                     \
  template void BatchTerminalStates<N>(SimdPath, const ChainModel<N>&, const TimeGrid&,                               \
                                       std::span<const JointHarmonics<double>>, const ChainState<double, N>&,         \
                                       std::span<ChainState<double, N>>);                                             \
  template bool BatchTangentStates<N>(SimdPath, const ChainModel<N>&, const TimeGrid&, const JointHarmonics<Seeded>&, \
                                      const ChainState<Seeded, N>&, int, int, int, ChainState<double, N>*,            \
                                      std::span<double>);
PENDUBENCH_BATCH_CHAIN(2)
PENDUBENCH_BATCH_CHAIN(3)
PENDUBENCH_BATCH_CHAIN(4)
PENDUBENCH_BATCH_CHAIN(5)
PENDUBENCH_BATCH_CHAIN(6)
#undef PENDUBENCH_BATCH_CHAIN
static_assert(kMaxLinks == 6, "instantiate BatchTerminalStates for every chain size");

}  // namespace pendubench
