// The Pendubot's four terminal conditions are dependent: the torque has zero mean over its period
// and dL/dt = tau1 (eq. 11), so the angular momentum at tf equals that at the start whatever theta
// is, and q2'(tf) = 0 with L(tf) = 0 already gives q1'(tf) = 0. Equality-constrained solvers that
// need independent constraint gradients (SQP, interior point) keep only the independent rows.
#pragma once

#include <string>
#include <vector>

#include "core/objective.h"

namespace pendubench {

// Rows of the m x n matrix a (row-major) that are independent: each kept row keeps more than
// tol * (largest row norm) after projecting out the rows kept before it (modified Gram-Schmidt).
std::vector<int> IndependentRows(const std::vector<double>& a, int m, int n, double tol);

// The constraints a solver that needs independent gradients keeps: the rows independent at the
// start (IndependentRows of the constraint Jacobian there, one derivative rollout through the
// Objective), unless the start is degenerate (e.g. all amplitudes zero) and shows fewer than the
// problem's structural rank (Problem::independent_constraints): then the structural rows, and
// *note says so. rank_tol <= 0 or a single constraint: all rows, nothing evaluated.
std::vector<int> KeptConstraints(Objective& objective, std::span<const double> start, double rank_tol,
                                 std::string* note);

}  // namespace pendubench
