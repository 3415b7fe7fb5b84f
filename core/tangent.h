// Forward-mode sensitivities of the fast rollout: the end state of a run of grid steps and its
// derivatives with respect to theta (and optionally the start state), by ceres::Jet through the same
// RolloutSteps that gives the values.
//
// Why only two Jet widths: each width instantiates the whole 12-stage rollout once more, and that is
// most of the build. Widths 8 (Case A's Jacobian, 7 free parameters) and 12 (its multiple-shooting
// segments, 7 + 4 directions) serve today's cases in one pass; more directions are taken in passes of
// 12, each pass a rollout seeded with the next block of directions (forward mode is exact per
// direction, so the blocks join without approximation).
#pragma once

#include <span>

#include "core/fourier.h"
#include "core/model.h"
#include "core/rollout.h"

namespace pendubench {

// The widths compiled; kTangentWidths[0] serves up to 8 directions, the last one every pass beyond.
inline constexpr int kTangentWidths[] = {8, 12};

// The state after the grid steps [step_begin, step_end) from `start` (the state at step_begin) under
// the layout's torque, and d end / d(theta[, start]) row-major 4 x dirs, dirs = n (with_start false)
// or n + 4 (true: theta columns first, then q1, q2, q1', q2' of the start). False on a non-finite
// value or derivative. The caller has checked theta, the range and the Jacobian's size.
bool TangentRollout(const PendubotModel& model, const TimeGrid& grid, const ControllerLayout& layout,
                    std::span<const double> theta, const State<double>& start, bool with_start, int step_begin,
                    int step_end, State<double>* end, std::span<double> jacobian);

}  // namespace pendubench
