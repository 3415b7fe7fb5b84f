// Numbers and lists as text, one way everywhere: CSV, TOML, JSON side files and messages.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace pendubench {

// The shortest text that reads back to the same double (std::to_chars), e.g. 0.42389644 and
// 1e-10; "nan", "inf" and "-inf" for the non-finite values.
std::string FormatNumber(double v);

// Text for tables meant to be read, not read back: `precision` as printf's %.Nf, %.Ne or %.Ng.
enum class NumberStyle { kFixed, kScientific, kGeneral };
std::string FormatNumber(double v, NumberStyle style, int precision);

// The parts with `separator` between them.
std::string Join(const std::vector<std::string>& parts, std::string_view separator = ", ");

}  // namespace pendubench
