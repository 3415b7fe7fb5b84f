// The multiple-shooting formulation of the steering problem, one definition for every method that
// solves it (ipopt.multiple_shooting, ceres.lm.multiple_shooting): the grid's steps are cut into K
// equal ranges; the variables are z = (theta, s_1, ..., s_{K-1}), theta within the box and each s_k
// the state (size S, unbounded) at the start of segment k + 1; the equalities g(z) = 0 are the
// continuity of each segment's end with the next start (S each) and the terminal conditions at the
// last segment's end (the problem's independent terminal rows). The initial states come from a
// single-shooting rollout of the start. Every evaluation is at theta inside the box: an entry whose
// box spans one period of the fitness (a phase) wrapped, the others clamped.
//
// Cost: all segments evaluated once = 1 rollout (one period's steps); their Jacobians = one
// derivative rollout (n + 1) plus S rollouts for the extra Jet components of the start states;
// cached by point, so asking twice at one point is charged once. The Objective sees the true
// single-shooting point through Evaluate once per point whose continuity and terminal errors are all
// below kFeasibleCheck (so the eps0 target can stop the solve); the method records its final
// iterate itself (Objective::Evaluate of Theta(z)). Needs a problem that offers shooting segments.
#pragma once

#include <span>
#include <vector>

#include "core/model.h"
#include "core/objective.h"

namespace pendubench {

class MultipleShooting {
 public:
  static constexpr double kFeasibleCheck = 1e-6;  // max |g| below which the true point is evaluated
  // The most one evaluation of the segments' Jacobians costs on any arm: n + 1 + S with S the
  // largest arm's state (2 kMaxLinks); with the final iterate's evaluation, what a method's solve
  // may spend past its budget (Optimizer::MaxBatchCost).
  static constexpr long MaxOvershoot(int dimension) { return dimension + 1 + 2 * kMaxLinks + 1; }

  // segments: K >= 1, at most the problem's steps (the methods' CheckSetup says so).
  MultipleShooting(Objective& objective, int segments);

  int parameters() const { return n_; }  // n: theta's size
  int variables() const { return nz_; }  // n + S (K - 1)
  int equalities() const { return m_; }  // S (K - 1) + terminal rows
  int nonzeros() const { return nnz_; }  // of dg/dz

  // z0: theta and the states at the segment boundaries of its single-shooting rollout (one rollout
  // through the Objective). False if that rollout fails.
  bool Initialise(std::span<const double> theta, std::vector<double>* z0);

  // Makes g (and, when jacobian, the segment Jacobians) current at z, evaluating through the
  // Objective unless they already are. False on a failed rollout or once the Objective has stopped
  // (then refused() is set and nothing is evaluated).
  bool At(std::span<const double> z, bool jacobian);
  const std::vector<double>& g() const { return g_; }
  // The last z asked for (theta inside the box, as evaluated); empty before the first At.
  const std::vector<double>& last() const { return z_; }
  // dg/dz of the last At(z, true), dense row-major equalities x variables.
  void DenseJacobian(std::span<double> out) const;

  // The nonzeros of dg/dz in one fixed order: f(row, column, value) with the values of the last
  // At(z, true); with values = false f(row, column, 0) (the structure alone).
  template <typename F>
  void ForEachEntry(bool values, F&& f) const {
    const int w = n_ + s_;
    for (int k = 0; k < k_; ++k) {
      const bool last = k + 1 == k_;
      const int count = last ? static_cast<int>(terminal_rows_.size()) : s_;
      for (int t = 0; t < count; ++t) {
        const int i = last ? terminal_rows_[t] : t;  // state component
        const int row = s_ * k + t;
        const size_t base = static_cast<size_t>(k * s_ + i) * w;
        auto at = [&](size_t index) { return values ? jac_[index] : 0.0; };
        for (int j = 0; j < n_; ++j) f(row, j, at(base + j));
        if (k >= 1)
          for (int c = 0; c < s_; ++c) f(row, n_ + s_ * (k - 1) + c, at(base + n_ + c));
        if (!last) f(row, n_ + s_ * k + i, values ? -1.0 : 0.0);  // minus the next start
      }
    }
  }

  bool refused() const { return refused_; }
  // Whether theta's j-th entry is periodic (Problem::periods) with a box spanning a whole period: a
  // method may leave it unbounded, since every evaluation wraps it into the box.
  bool wraps(int j) const { return period_[j] > 0; }
  // theta of z inside the box: periodic entries wrapped, the others clamped (guards an iterate's
  // rounding past a bound).
  std::vector<double> Theta(std::span<const double> z) const;

 private:
  Objective& objective_;
  Bounds box_;
  std::vector<double> period_;  // per theta entry: its period where wraps(j), else 0
  int n_, s_, k_, nz_, m_ = 0, nnz_ = 0;
  std::vector<double> initial_, target_;
  std::vector<int> terminal_rows_;  // state components constrained at tf
  std::vector<int> begin_;          // segment k covers steps [begin_[k], begin_[k + 1])
  std::vector<double> z_, g_, jac_, ends_;
  bool have_g_ = false, have_jac_ = false, checked_ = false, ok_ = false, refused_ = false;
};

}  // namespace pendubench
