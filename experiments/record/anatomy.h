// Failure anatomy: where an unsuccessful run ended, from its best point and the case's box. A reader
// of the summary sees why a method fails, not only that it does (runs.csv column `ended_at`).
#pragma once

#include <span>
#include <string>

#include "core/fourier.h"

namespace pendubench {

// One of (checked in this order):
//   ""                 the run succeeded (nothing to explain) or has no point
//   "error"            a numerical failure or a backend error ended it
//   "low_energy_basin" w within 0.1% of the box width of its lower bound and every free amplitude below
//                      5% of its bound: the slow, nearly torque-free partial move that the paper's
//                      fitness rewards when its position weight beta is small against E
//   "bound:NAMES"      free parameters within 1e-6 of the box width of a bound ("bound:phi2+w")
//   "elsewhere"        an interior point
std::string EndedAt(const ControllerLayout& layout, std::span<const double> theta, bool success, bool error);

}  // namespace pendubench
