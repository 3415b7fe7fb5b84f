// The two-link rollout over a SIMD batch of points, one point per lane of xsimd::batch<double, Arch>.
// Included only by the per-ISA files (core/batch_avx2.cc, core/batch_avx512.cc), each compiled with
// its own -m flags; everything else reaches it through core/batch.h.
//
// Every lane does the scalar rollout's arithmetic in the scalar's order: +, -, *, / per lane are the
// same IEEE operations, the files are compiled with -ffp-contract=off (no fused multiply-adds the
// scalar build does not make), and the few sines and cosines (per step, of the anchor q2) are taken
// per lane by the same libm sincos. A lane's result therefore equals the scalar rollout's, whatever the
// batch width, its neighbours in the batch or the ISA.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>

#include <xsimd/xsimd.hpp>

#include "core/rollout.h"

namespace pendubench {
namespace rollout_detail {

template <class Arch>
struct ScalarTraits<xsimd::batch<double, Arch>> {
  using B = xsimd::batch<double, Arch>;
  using Primal = B;
  static constexpr std::size_t kLanes = B::size;
  static B Value(const B& x) { return x; }
  static void SinCos(const B& x, B* s, B* c) {
    alignas(64) double xv[kLanes], sv[kLanes], cv[kLanes];
    x.store_aligned(xv);
    for (std::size_t l = 0; l < kLanes; ++l) ::sincos(xv[l], &sv[l], &cv[l]);
    *s = B::load_aligned(sv);
    *c = B::load_aligned(cv);
  }
  static void SinCosPrimal(const B& x, B* s, B* c) { SinCos(x, s, c); }
  // rollout_detail::SinCosNear lane by lane: the Taylor form where |q - q0| <= 1/8, sincos elsewhere
  // (taken only when some lane needs it, and chosen per lane).
  static void SinCosNear(const B& q, const B& q0, const B& s0, const B& c0, B* s, B* c) {
    const B d = q - q0;
    const auto near = xsimd::abs(d) <= B(0.125);  // false for NaN, as in the scalar test
    const B d2 = d * d;
    const B sd = d * (1.0 + d2 * (-1.0 / 6 + d2 * (1.0 / 120 + d2 * (-1.0 / 5040 + d2 * (1.0 / 362880)))));
    const B cm1 = d2 * (-0.5 + d2 * (1.0 / 24 + d2 * (-1.0 / 720 + d2 * (1.0 / 40320 + d2 * (-1.0 / 3628800)))));
    *s = s0 + (s0 * cm1 + c0 * sd);
    *c = c0 + (c0 * cm1 - s0 * sd);
    if (xsimd::all(near)) return;
    B sf, cf;
    SinCos(q, &sf, &cf);
    *s = xsimd::select(near, *s, sf);
    *c = xsimd::select(near, *c, cf);
  }
};

}  // namespace rollout_detail

// x(tf) of each h[i] from x0 by Rollout<DefaultScheme>, kLanes points at a time; a short last batch
// is padded with copies of its last point. All h share d (one controller layout).
template <class Arch>
void TerminalStatesLanes(const PendubotModel& model, const TimeGrid& grid, std::span<const Harmonics<double>> h,
                         const State<double>& x0, std::span<State<double>> out) {
  using B = xsimd::batch<double, Arch>;
  constexpr std::size_t L = B::size;
  for (std::size_t first = 0; first < h.size(); first += L) {
    const std::size_t count = std::min(L, h.size() - first);
    Harmonics<B> hb;
    hb.d = h[first].d;
    alignas(64) double lane[L];
    auto gather = [&](auto member) {
      for (std::size_t l = 0; l < L; ++l) lane[l] = member(h[first + std::min(l, count - 1)]);
      return B::load_aligned(lane);
    };
    hb.w = gather([](const Harmonics<double>& p) { return p.w; });
    for (int i = 0; i < hb.d; ++i) {
      hb.a[i] = gather([i](const Harmonics<double>& p) { return p.a[i]; });
      hb.phi[i] = gather([i](const Harmonics<double>& p) { return p.phi[i]; });
    }
    const State<B> x = Rollout<DefaultScheme>(model, grid, hb, x0);
    alignas(64) double q1[L], q2[L], dq1[L], dq2[L];
    x.q1.store_aligned(q1);
    x.q2.store_aligned(q2);
    x.dq1.store_aligned(dq1);
    x.dq2.store_aligned(dq2);
    for (std::size_t l = 0; l < count; ++l) out[first + l] = {q1[l], q2[l], dq1[l], dq2[l]};
  }
}

}  // namespace pendubench
