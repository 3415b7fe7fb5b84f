#include "core/batch.h"

#include <cstdlib>
#include <stdexcept>
#include <string_view>

namespace pendubench {

// Defined in core/batch_avx2.cc and core/batch_avx512.cc (compiled with their own -m flags).
void TerminalStatesAvx2(const PendubotModel& model, const TimeGrid& grid, std::span<const Harmonics<double>> h,
                        const State<double>& x0, std::span<State<double>> out);
void TerminalStatesAvx512(const PendubotModel& model, const TimeGrid& grid, std::span<const Harmonics<double>> h,
                          const State<double>& x0, std::span<State<double>> out);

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

void BatchTerminalStates(SimdPath path, const PendubotModel& model, const TimeGrid& grid,
                         std::span<const Harmonics<double>> h, const State<double>& x0, std::span<State<double>> out) {
  if (out.size() != h.size()) throw std::invalid_argument("BatchTerminalStates: out and h differ in size");
  if (std::string_view(grid.scheme()) != DefaultScheme::kName)
    throw std::invalid_argument("BatchTerminalStates: the grid was built for another scheme");
  for (const Harmonics<double>& p : h)
    if (p.d != grid.harmonics())
      throw std::invalid_argument("BatchTerminalStates: harmonic count differs from the grid's");
  if (!SimdPathSupported(path))
    throw std::invalid_argument(std::string("BatchTerminalStates: this CPU or build cannot run the ") + ToString(path) +
                                " path");
  switch (path) {
    case SimdPath::kScalar:
      for (size_t i = 0; i < h.size(); ++i) out[i] = Rollout<DefaultScheme>(model, grid, h[i], x0);
      return;
    case SimdPath::kAvx2:
#if defined(PENDUBENCH_HAVE_SIMD_PATHS)
      TerminalStatesAvx2(model, grid, h, x0, out);
#endif
      return;
    case SimdPath::kAvx512:
#if defined(PENDUBENCH_HAVE_SIMD_PATHS)
      TerminalStatesAvx512(model, grid, h, x0, out);
#endif
      return;
  }
}

}  // namespace pendubench
