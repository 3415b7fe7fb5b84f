// A Problem that forwards to another and records every point it is asked to evaluate, so tests
// can check that an optimizer stays inside the bounds.
#pragma once

#include <mutex>
#include <vector>

#include "core/problem_interface.h"

namespace pendubench::testing {

class RecordingProblem final : public Problem {
 public:
  explicit RecordingProblem(const Problem& inner) : inner_(inner) {}

  int num_parameters() const override { return inner_.num_parameters(); }
  Bounds bounds() const override { return inner_.bounds(); }
  int num_residuals() const override { return inner_.num_residuals(); }
  int num_constraints() const override { return inner_.num_constraints(); }
  double eps0() const override { return inner_.eps0(); }
  double Fitness(std::span<const double> x) const override { return Note(x), inner_.Fitness(x); }
  bool Residuals(std::span<const double> x, std::span<double> r) const override {
    return Note(x), inner_.Residuals(x, r);
  }
  bool Jacobian(std::span<const double> x, std::span<double> r, std::span<double> j) const override {
    return Note(x), inner_.Jacobian(x, r, j);
  }
  bool Constraints(std::span<const double> x, std::span<double> c, double* f) const override {
    return Note(x), inner_.Constraints(x, c, f);
  }
  bool ConstraintJacobian(std::span<const double> x, std::span<double> c, std::span<double> j,
                          double* f) const override {
    return Note(x), inner_.ConstraintJacobian(x, c, j, f);
  }
  TerminalReport Verify(std::span<const double> x) const override { return inner_.Verify(x); }
  TerminalReport Evaluate(std::span<const double> x) const override { return inner_.Evaluate(x); }

  // Points evaluated outside the bounds.
  int outside() const {
    const Bounds b = bounds();
    int count = 0;
    for (const auto& p : points_)
      for (size_t j = 0; j < p.size(); ++j)
        if (!(p[j] >= b.lower[j] && p[j] <= b.upper[j])) {
          ++count;
          break;
        }
    return count;
  }
  size_t evaluated() const { return points_.size(); }

 private:
  void Note(std::span<const double> x) const {
    std::lock_guard<std::mutex> lock(mutex_);
    points_.emplace_back(x.begin(), x.end());
  }
  const Problem& inner_;
  mutable std::mutex mutex_;
  mutable std::vector<std::vector<double>> points_;
};

}  // namespace pendubench::testing
