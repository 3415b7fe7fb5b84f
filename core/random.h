// The project's random numbers: seeds derived by hashing names, uniform draws from raw
// std::mt19937_64 bits (the standard distributions differ between standard libraries; ours must not),
// and the one seeded start every local method gets when none is given.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/fourier.h"

namespace pendubench {

// FNV-1a 64 over the bytes, then the SplitMix64 finaliser: stable across platforms.
uint64_t HashStrings(const std::vector<std::string>& parts);

// A uniform draw in [0, 1) from 64 raw bits.
double Uniform01(uint64_t bits);

// The seeded uniform point of the box that a run with this seed starts from (`run` and `solve`
// alike): mt19937_64 seeded with HashStrings({"start", seed}), one draw per parameter in order.
std::vector<double> DrawUniformStart(uint64_t seed, const Bounds& box);

}  // namespace pendubench
