// Numbers and lists as text, one way everywhere (CSV, TOML, JSON, messages).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace pendubench {

// The shortest text that reads back as the same double (std::to_chars); "nan", "inf", "-inf".
std::string FormatNumber(double v);

// The parts separated by sep.
std::string Join(const std::vector<std::string>& parts, std::string_view sep = ", ");

}  // namespace pendubench
