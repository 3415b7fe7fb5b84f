#include "experiments/cli/checks.h"

#include <charconv>
#include <cmath>
#include <limits>

#include "core/format.h"

namespace pendubench {
namespace {

// The whole text as a T, or nothing (trailing characters, out of range, empty).
template <typename T>
bool ParseWhole(const std::string& s, T* v) {
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, *v);
  return r.ec == std::errc() && r.ptr == end;
}

}  // namespace

CLI::Validator FiniteNumber(double lo, bool open, double hi) {
  std::string rule = "a finite number " + std::string(open ? "> " : ">= ") + FormatNumber(lo);
  if (hi < std::numeric_limits<double>::max()) rule += " and <= " + FormatNumber(hi);
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        double v = 0;
        const bool ok = ParseWhole(s, &v) && std::isfinite(v) && (open ? v > lo : v >= lo) && v <= hi;
        return ok ? "" : "must be " + rule + ", got '" + s + "'";
      },
      rule);
}

CLI::Validator IntegerIn(int64_t lo, int64_t hi) {
  const std::string rule = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        int64_t v = 0;
        const bool ok = ParseWhole(s, &v) && v >= lo && v <= hi;
        return ok ? "" : "must be " + rule + ", got '" + s + "'";
      },
      rule);
}

CLI::Validator SeedText() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        uint64_t v = 0;
        return ParseWhole(s, &v) ? "" : "must be an integer in [0, 18446744073709551615], got '" + s + "'";
      },
      "an integer in [0, 2^64 - 1]");
}

}  // namespace pendubench
