#include "core/random.h"

#include <random>

namespace pendubench {

uint64_t HashStrings(const std::vector<std::string>& parts) {
  uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a 64
  for (const std::string& p : parts) {
    for (unsigned char ch : p) h = (h ^ ch) * 0x100000001b3ULL;
    h = (h ^ 0x1fU) * 0x100000001b3ULL;  // unit separator: ("ab","c") != ("a","bc")
  }
  h += 0x9e3779b97f4a7c15ULL;  // SplitMix64 finaliser
  h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ULL;
  h = (h ^ (h >> 27)) * 0x94d049bb133111ebULL;
  return h ^ (h >> 31);
}

double Uniform01(uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

std::vector<double> DrawUniformStart(uint64_t seed, const Bounds& box) {
  std::mt19937_64 rng(HashStrings({"start", std::to_string(seed)}));
  std::vector<double> x(box.lower.size());
  for (size_t j = 0; j < x.size(); ++j) x[j] = box.lower[j] + Uniform01(rng()) * (box.upper[j] - box.lower[j]);
  return x;
}

}  // namespace pendubench
