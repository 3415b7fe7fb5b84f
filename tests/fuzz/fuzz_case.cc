// Fuzz target: a case file. Every input is either a valid Case or refused with an InputError (a
// toml::parse_error for bad syntax); anything else (another exception, a crash, a sanitizer
// report, a Case that breaks its invariants) is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "core/case.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  toml::table table;
  try {
    table = toml::parse(text, std::string_view("fuzz.toml"));
  } catch (const toml::parse_error&) {
    return 0;
  }
  try {
    const pendubench::Case c = pendubench::ParseCase(table, "fuzz.toml");
    // What the loader promises downstream code: one entry per joint everywhere, M positive
    // definite for two links in closed form (a longer chain's links are checked by ChainFromLinks).
    const size_t n = static_cast<size_t>(c.links());
    if (n < 2 || n > static_cast<size_t>(pendubench::kMaxLinks) || c.start_q.size() != n || c.start_dq.size() != n ||
        c.target_q.size() != n || c.beta.size() != n)
      std::abort();
    if (n == 2) {
      const pendubench::ModelParams m = pendubench::LumpedFromChain(c.model);
      if (!(m.a2 > 0 && m.a1 * m.a2 > m.a3 * m.a3)) std::abort();
    }
    if (!(c.eps0 > 0) || c.layout.num_free() < 1 ||
        c.integrator.resolved_steps() > pendubench::IntegratorSettings::kMaxSteps)
      std::abort();
    for (const pendubench::ParameterSpec& p : c.layout.parameters())
      if (!p.free && !(p.value >= p.lower && p.value <= p.upper)) std::abort();
  } catch (const pendubench::InputError&) {
  }
  return 0;
}
