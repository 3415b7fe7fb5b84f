#include "core/format.h"

#include <charconv>
#include <cmath>
#include <system_error>

namespace pendubench {
namespace {

std::string NonFinite(double v) { return std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf"; }

}  // namespace

std::string FormatNumber(double v) {
  if (!std::isfinite(v)) return NonFinite(v);
  char buf[32];  // the longest shortest form, "-2.2250738585072014e-308", has 24 characters
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string FormatNumber(double v, NumberStyle style, int precision) {
  if (!std::isfinite(v)) return NonFinite(v);
  const std::chars_format format = style == NumberStyle::kFixed        ? std::chars_format::fixed
                                   : style == NumberStyle::kScientific ? std::chars_format::scientific
                                                                       : std::chars_format::general;
  char buf[400];  // %.17f of 1e308 has 326 characters
  const auto r = std::to_chars(buf, buf + sizeof buf, v, format, precision);
  if (r.ec != std::errc()) return FormatNumber(v);  // only for absurd precisions: still exact
  return std::string(buf, r.ptr);
}

std::string Join(const std::vector<std::string>& parts, std::string_view separator) {
  std::string s;
  for (size_t i = 0; i < parts.size(); ++i) {
    if (i) s += separator;
    s += parts[i];
  }
  return s;
}

}  // namespace pendubench
