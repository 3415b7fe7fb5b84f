#include "core/format.h"

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>

namespace pendubench {
namespace {

double ReadBack(const std::string& s) {
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  EXPECT_EQ(r.ptr, s.data() + s.size()) << s;
  return v;
}

TEST(FormatNumber, ShortestTextReadsBackExactly) {
  EXPECT_EQ(FormatNumber(0.42389644), "0.42389644");  // %.17g wrote 0.42389643999999999
  EXPECT_EQ(FormatNumber(1e-10), "1e-10");
  EXPECT_EQ(FormatNumber(2.0), "2");
  EXPECT_EQ(FormatNumber(-0.0), "-0");
  EXPECT_EQ(FormatNumber(0.1 + 0.2), "0.30000000000000004");
  std::mt19937_64 rng(7);
  for (int i = 0; i < 20000; ++i) {
    uint64_t bits = rng();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    if (!std::isfinite(v)) continue;
    const std::string s = FormatNumber(v);
    const double back = ReadBack(s);
    ASSERT_EQ(std::memcmp(&back, &v, sizeof v), 0) << s;
    // Shortest: no longer than the shortest %.Ng text that reads back.
    for (int n = 1; n <= 17; ++n) {
      char g[400];
      std::snprintf(g, sizeof g, "%.*g", n, v);
      if (std::strtod(g, nullptr) != v) continue;
      EXPECT_LE(s.size(), std::strlen(g)) << s << " vs " << g;
      break;
    }
  }
}

TEST(FormatNumber, NonFiniteValuesHaveNames) {
  EXPECT_EQ(FormatNumber(std::nan("")), "nan");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(FormatNumber(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(FormatNumber(std::nan(""), NumberStyle::kFixed, 3), "nan");
}

TEST(FormatNumber, DisplayStylesMatchPrintf) {
  const double values[] = {0.0, 1.0, -3.14159265, 65520.0, 4.7e-8, 1.234567e21, 0.0005, 1e300};
  const struct {
    NumberStyle style;
    const char* fmt;
    int precision;
  } styles[] = {{NumberStyle::kFixed, "%.*f", 4},
                {NumberStyle::kFixed, "%.*f", 0},
                {NumberStyle::kScientific, "%.*e", 2},
                {NumberStyle::kGeneral, "%.*g", 3},
                {NumberStyle::kGeneral, "%.*g", 6}};
  for (double v : values)
    for (const auto& st : styles) {
      char expected[400];
      std::snprintf(expected, sizeof expected, st.fmt, st.precision, v);
      EXPECT_EQ(FormatNumber(v, st.style, st.precision), expected) << st.fmt << " " << v;
    }
}

TEST(Join, PutsTheSeparatorBetweenParts) {
  EXPECT_EQ(Join({}), "");
  EXPECT_EQ(Join({"a"}), "a");
  EXPECT_EQ(Join({"a", "b", "c"}), "a, b, c");
  EXPECT_EQ(Join({"a", "", "c"}, ","), "a,,c");
}

}  // namespace
}  // namespace pendubench
