// Fuzz target: the [theta] table of a solution file, read against Case A's layout. Either a theta
// inside the box or an InputError.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "experiments/io/theta_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const pendubench::ControllerLayout layout = pendubench::ControllerLayout::Paper(4);
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  toml::table table;
  try {
    table = toml::parse(text, std::string_view("fuzz.toml"));
  } catch (const toml::parse_error&) {
    return 0;
  }
  try {
    const std::vector<double> theta = pendubench::ParseSolutionTheta(table, "fuzz.toml", layout);
    const pendubench::Bounds b = layout.bounds();
    if (theta.size() != b.lower.size()) std::abort();
    for (size_t k = 0; k < theta.size(); ++k)
      if (!(theta[k] >= b.lower[k] && theta[k] <= b.upper[k])) std::abort();
  } catch (const pendubench::InputError&) {
  }
  return 0;
}
