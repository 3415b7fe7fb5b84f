// Fuzz target: the number formatter. The shortest text reads back to the same bits, and the
// display styles agree with printf for any double and precision.
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "core/format.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < sizeof(double) + 1) return 0;
  double v;
  std::memcpy(&v, data, sizeof v);
  const std::string s = pendubench::FormatNumber(v);
  if (std::isfinite(v)) {
    double back = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), back);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size() || std::memcmp(&back, &v, sizeof v) != 0) std::abort();
  } else if (s != (std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf")) {
    std::abort();
  }
  const int precision = data[sizeof(double)] % 18;
  const char* formats[] = {"%.*f", "%.*e", "%.*g"};
  const pendubench::NumberStyle styles[] = {pendubench::NumberStyle::kFixed, pendubench::NumberStyle::kScientific,
                                            pendubench::NumberStyle::kGeneral};
  for (int k = 0; k < 3 && std::isfinite(v); ++k) {
    char expected[400];
    std::snprintf(expected, sizeof expected, formats[k], precision, v);
    if (pendubench::FormatNumber(v, styles[k], precision) != expected) std::abort();
  }
  return 0;
}
