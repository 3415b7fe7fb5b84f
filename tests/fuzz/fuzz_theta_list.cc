// Fuzz target: a `--theta` / `--start` list. Either as many finite numbers as the layout has free
// parameters, or std::invalid_argument.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "experiments/io/theta_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const pendubench::ControllerLayout layout = pendubench::ControllerLayout::Paper(4);
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const std::vector<double> theta = pendubench::ParseThetaList(text, layout, "--start");
    if (static_cast<int>(theta.size()) != layout.num_free()) std::abort();
    for (double v : theta)
      if (!std::isfinite(v)) std::abort();
    pendubench::CheckThetaInBounds(theta, layout, "--theta");
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
