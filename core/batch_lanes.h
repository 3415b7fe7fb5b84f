// The chain rollout over a SIMD batch of points, one point per lane of xsimd::batch<double, Arch>.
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
#include <array>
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
  // rollout_detail::SinCosNear lane by lane: the Taylor form where |q - q0| <= 1/8, libm's sincos
  // in the lanes farther off (only in those: violent points of a swarm leave the Taylor range often).
  static void SinCosNear(const B& q, const B& q0, const B& s0, const B& c0, B* s, B* c) {
    const B d = q - q0;
    const auto near = xsimd::abs(d) <= B(0.125);  // false for NaN, as in the scalar test
    const B d2 = d * d;
    const B sd = d * (1.0 + d2 * (-1.0 / 6 + d2 * (1.0 / 120 + d2 * (-1.0 / 5040 + d2 * (1.0 / 362880)))));
    const B cm1 = d2 * (-0.5 + d2 * (1.0 / 24 + d2 * (-1.0 / 720 + d2 * (1.0 / 40320 + d2 * (-1.0 / 3628800)))));
    *s = s0 + (s0 * cm1 + c0 * sd);
    *c = c0 + (c0 * cm1 - s0 * sd);
    if (xsimd::all(near)) return;
    alignas(64) bool nv[kLanes];
    alignas(64) double qv[kLanes], sv[kLanes], cv[kLanes];
    near.store_aligned(nv);
    q.store_aligned(qv);
    s->store_aligned(sv);
    c->store_aligned(cv);
    for (std::size_t l = 0; l < kLanes; ++l)
      if (!nv[l]) ::sincos(qv[l], &sv[l], &cv[l]);
    *s = B::load_aligned(sv);
    *c = B::load_aligned(cv);
  }
};

}  // namespace rollout_detail

// The series of points pick(0), ..., pick(count - 1), one per lane; a short batch is padded with
// copies of its last point. All share d (one controller layout).
template <class B, class Pick>
Harmonics<B> GatherHarmonics(std::size_t count, Pick pick) {
  Harmonics<B> hb;
  hb.d = pick(0).d;
  alignas(64) double lane[B::size];
  auto gather = [&](auto member) {
    for (std::size_t l = 0; l < B::size; ++l) lane[l] = member(pick(std::min(l, count - 1)));
    return B::load_aligned(lane);
  };
  hb.w = gather([](const Harmonics<double>& p) { return p.w; });
  for (int i = 0; i < hb.d; ++i) {
    hb.a[i] = gather([i](const Harmonics<double>& p) { return p.a[i]; });
    hb.phi[i] = gather([i](const Harmonics<double>& p) { return p.phi[i]; });
  }
  return hb;
}

// The lanes of x as doubles.
template <class B>
std::array<double, B::size> Lanes(const B& x) {
  alignas(64) std::array<double, B::size> v;
  x.store_aligned(v.data());
  return v;
}

// x(tf) of each h[i] from x0 by the chain rollout (ChainRolloutSteps, all steps), kLanes points at a
// time; all h share the layout.
template <class Arch, int N>
void TerminalStatesLanes(const ChainModel<N>& model, const TimeGrid& grid, std::span<const JointHarmonics<double>> h,
                         const ChainState<double, N>& x0, std::span<ChainState<double, N>> out) {
  using B = xsimd::batch<double, Arch>;
  constexpr std::size_t L = B::size;
  ChainState<B, N> xb0;
  for (int j = 0; j < N; ++j) {
    xb0.q[j] = B(x0.q[j]);
    xb0.dq[j] = B(x0.dq[j]);
  }
  for (std::size_t first = 0; first < h.size(); first += L) {
    const std::size_t count = std::min(L, h.size() - first);
    JointHarmonics<B> hb;
    hb.joints = h[first].joints;
    for (int s = 0; s < hb.joints; ++s)
      hb.joint[s] =
          GatherHarmonics<B>(count, [&](std::size_t l) -> const Harmonics<double>& { return h[first + l].joint[s]; });
    const ChainState<B, N> x = rollout_detail::ChainRolloutFlat<DefaultScheme>(
        model, grid, hb, xb0, 0, grid.steps(), [](int, const auto&, const auto&, const auto&) {});
    for (int j = 0; j < N; ++j) {
      const auto q = Lanes(x.q[j]), dq = Lanes(x.dq[j]);
      for (std::size_t l = 0; l < count; ++l) {
        out[first + l].q[j] = q[l];
        out[first + l].dq[j] = dq[l];
      }
    }
  }
}

}  // namespace pendubench
