// Decision vectors a user gives: `--theta`/`--start` lists and the [theta] table of a solution
// file, read against a case's controller layout. Kept apart from the writers in files.h so that the
// fuzz targets (tests/fuzz/) build these parsers alone.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "core/fourier.h"
#include "core/toml_view.h"

namespace pendubench {

// Reads [theta] of a solution file; fixed parameters may be omitted or must equal the case's, free
// ones must lie in their bounds. Throws InputError naming the file and key.
std::vector<double> ReadSolutionTheta(const std::string& path, const ControllerLayout& layout);
// The same from a parsed table; `source` names it in messages.
std::vector<double> ParseSolutionTheta(const toml::table& table, const std::string& source,
                                       const ControllerLayout& layout);
// Parses "4.57,3.81,..." into the free parameters in the layout's order; errors name `flag`.
std::vector<double> ParseThetaList(const std::string& text, const ControllerLayout& layout,
                                   const std::string& flag = "--theta");

// Refuses a theta outside the layout's box: "FLAG: NAME must lie in its bounds [lo, hi], got v".
void CheckThetaInBounds(std::span<const double> theta, const ControllerLayout& layout, const std::string& flag);

}  // namespace pendubench
