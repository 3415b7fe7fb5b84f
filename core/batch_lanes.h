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

#include "core/batch.h"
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

// ---- the tangent (forward-mode) rollout in SIMD lanes ----
//
// TangentLanes<B, K> is ceres::Jet<double, K * B::size> with its derivative part in K SIMD batches,
// one direction per lane: the value is a double, each direction's part is computed per lane by the
// very formula ceres::Jet (ceres/jet.h) uses for that element, e.g. f * g = (f.a g.a, f.a g.v +
// f.v g.a), s / g = (s / g.a, g.v (-s / (g.a g.a))), f / g with g.a's inverse and f.a / g.a as
// there. Jet's elementwise Eigen expressions make the same IEEE operations per direction, and
// neither build contracts them into fused multiply-adds (the scalar build has no FMA instructions,
// this file is compiled with -ffp-contract=off), so every direction equals the Jet rollout's bit
// for bit. The value's sines and cosines are the same libm calls as for a Jet.
template <class B, int K>
struct TangentLanes {
  double a;
  B v[K];
  TangentLanes() : a(0.0) {
    for (int k = 0; k < K; ++k) v[k] = B(0.0);
  }
  TangentLanes(double x) : a(x) {  // NOLINT: a constant, as T(x) makes it in the templated code
    for (int k = 0; k < K; ++k) v[k] = B(0.0);
  }
};

#define PENDUBENCH_TANGENT_OP(expr_a, expr_v)    \
  TangentLanes<B, K> r;                          \
  r.a = (expr_a);                                \
  for (int k = 0; k < K; ++k) r.v[k] = (expr_v); \
  return r

template <class B, int K>
inline TangentLanes<B, K> operator-(const TangentLanes<B, K>& f) {
  PENDUBENCH_TANGENT_OP(-f.a, -f.v[k]);
}
template <class B, int K>
inline TangentLanes<B, K> operator+(const TangentLanes<B, K>& f, const TangentLanes<B, K>& g) {
  PENDUBENCH_TANGENT_OP(f.a + g.a, f.v[k] + g.v[k]);
}
template <class B, int K>
inline TangentLanes<B, K> operator+(const TangentLanes<B, K>& f, double s) {
  PENDUBENCH_TANGENT_OP(f.a + s, f.v[k]);
}
template <class B, int K>
inline TangentLanes<B, K> operator+(double s, const TangentLanes<B, K>& f) {
  PENDUBENCH_TANGENT_OP(f.a + s, f.v[k]);
}
template <class B, int K>
inline TangentLanes<B, K> operator-(const TangentLanes<B, K>& f, const TangentLanes<B, K>& g) {
  PENDUBENCH_TANGENT_OP(f.a - g.a, f.v[k] - g.v[k]);
}
template <class B, int K>
inline TangentLanes<B, K> operator-(const TangentLanes<B, K>& f, double s) {
  PENDUBENCH_TANGENT_OP(f.a - s, f.v[k]);
}
template <class B, int K>
inline TangentLanes<B, K> operator-(double s, const TangentLanes<B, K>& f) {
  PENDUBENCH_TANGENT_OP(s - f.a, -f.v[k]);
}
template <class B, int K>
inline TangentLanes<B, K> operator*(const TangentLanes<B, K>& f, const TangentLanes<B, K>& g) {
  PENDUBENCH_TANGENT_OP(f.a * g.a, B(f.a) * g.v[k] + f.v[k] * B(g.a));
}
template <class B, int K>
inline TangentLanes<B, K> operator*(const TangentLanes<B, K>& f, double s) {
  PENDUBENCH_TANGENT_OP(f.a * s, f.v[k] * B(s));
}
template <class B, int K>
inline TangentLanes<B, K> operator*(double s, const TangentLanes<B, K>& f) {
  PENDUBENCH_TANGENT_OP(f.a * s, f.v[k] * B(s));
}
template <class B, int K>
inline TangentLanes<B, K> operator/(const TangentLanes<B, K>& f, const TangentLanes<B, K>& g) {
  const double g_a_inverse = 1.0 / g.a;
  const double f_a_by_g_a = f.a * g_a_inverse;
  PENDUBENCH_TANGENT_OP(f_a_by_g_a, (f.v[k] - B(f_a_by_g_a) * g.v[k]) * B(g_a_inverse));
}
template <class B, int K>
inline TangentLanes<B, K> operator/(double s, const TangentLanes<B, K>& g) {
  const double minus_s_g_a_inverse2 = -s / (g.a * g.a);
  PENDUBENCH_TANGENT_OP(s / g.a, g.v[k] * B(minus_s_g_a_inverse2));
}
template <class B, int K>
inline TangentLanes<B, K> operator/(const TangentLanes<B, K>& f, double s) {
  const double s_inverse = 1.0 / s;
  PENDUBENCH_TANGENT_OP(f.a * s_inverse, f.v[k] * B(s_inverse));
}
#undef PENDUBENCH_TANGENT_OP
// x op= y is x = x op y, as for ceres::Jet.
template <class B, int K, class Y>
inline TangentLanes<B, K>& operator+=(TangentLanes<B, K>& x, const Y& y) {
  return x = x + y;
}
template <class B, int K, class Y>
inline TangentLanes<B, K>& operator-=(TangentLanes<B, K>& x, const Y& y) {
  return x = x - y;
}
template <class B, int K, class Y>
inline TangentLanes<B, K>& operator*=(TangentLanes<B, K>& x, const Y& y) {
  return x = x * y;
}
template <class B, int K, class Y>
inline TangentLanes<B, K>& operator/=(TangentLanes<B, K>& x, const Y& y) {
  return x = x / y;
}

namespace rollout_detail {

// What the rollout needs of a TangentLanes: as for a Jet (rollout_detail::SinCos and SinCosNear of
// core/rollout.h): the value by libm's sincos or SinCosNear, the directions from d sin q = cos q dq.
template <class B, int K>
struct ScalarTraits<TangentLanes<B, K>> {
  using T = TangentLanes<B, K>;
  using Primal = double;
  static double Value(const T& x) { return x.a; }
  static void Chain(const T& x, double sa, double ca, T* s, T* c) {
    s->a = sa;
    c->a = ca;
    for (int k = 0; k < K; ++k) {
      s->v[k] = B(ca) * x.v[k];
      c->v[k] = B(-sa) * x.v[k];
    }
  }
  static void SinCos(const T& x, T* s, T* c) {
    double sa, ca;
    ::sincos(x.a, &sa, &ca);
    Chain(x, sa, ca, s, c);
  }
  static void SinCosPrimal(double x, double* s, double* c) { ::sincos(x, s, c); }
  static void SinCosNear(const T& q, double q0, double s0, double c0, T* s, T* c) {
    double sa, ca;
    rollout_detail::SinCosNear(q.a, q0, s0, c0, &sa, &ca);
    Chain(q, sa, ca, s, c);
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

namespace pendubench {

// The state after grid steps [step_begin, step_end) from x0 and its derivatives along the seeded
// directions (core/batch.h, BatchTangentStates), K * B::size directions per pass: the chain rollout
// (ChainRolloutFlat, as for the fitness lanes) over TangentLanes. dx is 2N x directions row-major.
// False on a non-finite value or derivative of a pass (the check ceres::Jet's rollout makes).
template <class Arch, int N, int K>
bool TangentStatesLanes(const ChainModel<N>& model, const TimeGrid& grid, const JointHarmonics<Seeded>& h,
                        const ChainState<Seeded, N>& x0, int directions, int step_begin, int step_end,
                        ChainState<double, N>* x, std::span<double> dx) {
  using B = xsimd::batch<double, Arch>;
  using T = TangentLanes<B, K>;
  constexpr int L = static_cast<int>(B::size), W = K * L;
  for (int first = 0; first < directions; first += W) {
    const int count = std::min(W, directions - first);
    auto seeded = [&](const Seeded& s) {
      T t(s.value);
      if (s.direction >= first && s.direction < first + count) {
        alignas(64) double lane[L] = {};
        const int j = s.direction - first;
        lane[j % L] = 1.0;
        t.v[j / L] = B::load_aligned(lane);
      }
      return t;
    };
    JointHarmonics<T> ht;
    ht.joints = h.joints;
    for (int s = 0; s < h.joints; ++s) {
      const Harmonics<Seeded>& hs = h.joint[s];
      Harmonics<T>& out = ht.joint[s];
      out.d = hs.d;
      out.w = seeded(hs.w);
      for (int i = 0; i < hs.d; ++i) {
        out.a[i] = seeded(hs.a[i]);
        out.phi[i] = seeded(hs.phi[i]);
      }
    }
    ChainState<T, N> xt0;
    for (int j = 0; j < N; ++j) {
      xt0.q[j] = seeded(x0.q[j]);
      xt0.dq[j] = seeded(x0.dq[j]);
    }
    const ChainState<T, N> xt = rollout_detail::ChainRolloutFlat<DefaultScheme>(
        model, grid, ht, xt0, step_begin, step_end, [](int, const auto&, const auto&, const auto&) {});
    for (int i = 0; i < 2 * N; ++i) {
      const T& v = i < N ? xt.q[i] : xt.dq[i - N];
      if (!std::isfinite(v.a)) return false;
      alignas(64) double lanes[W];
      for (int k = 0; k < K; ++k) v.v[k].store_aligned(lanes + k * L);
      for (int j = 0; j < W; ++j)
        if (!std::isfinite(lanes[j])) return false;
      for (int j = 0; j < count; ++j) dx[static_cast<size_t>(i) * directions + first + j] = lanes[j];
    }
    for (int j = 0; j < N; ++j) {
      x->q[j] = xt.q[j].a;
      x->dq[j] = xt.dq[j].a;
    }
  }
  return true;
}

}  // namespace pendubench
