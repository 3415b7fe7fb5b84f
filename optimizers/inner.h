// What the meta-optimizers (restarts, hybrid, portfolio) share: inner optimizers created by name
// with options passed under a role prefix, and uniform points drawn from a run's generator.
#pragma once

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "optimizers/optimizer.h"

namespace pendubench {

// Splits "role.key=value" entries off for an inner optimizer; the rest stay for the meta's own table.
OptionMap TakePrefixed(OptionMap* values, const std::string& role);

// Creates the inner optimizer of a role, with errors that say which role and option. Meta-optimizers
// are refused as inner methods; must_be_local refuses methods that take no start.
std::unique_ptr<Optimizer> MakeInner(const std::string& who, const std::string& role, const std::string& name,
                                     const OptionMap& options, bool must_be_local);

// A uniform point of the box, one Uniform01 draw per parameter from rng.
std::vector<double> UniformPoint(std::mt19937_64& rng, const Bounds& box);

}  // namespace pendubench
