// Fuzz target: a suite file, written to TMP/suites/ next to TMP/cases, a symlink to the committed
// cases, so that "../cases/case_a.toml" resolves as in experiments/suites/. Either a Suite within
// the run cap or std::invalid_argument.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "experiments/suite/suite.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  static const std::string path = [] {
    const fs::path dir = fs::temp_directory_path() / ("pendubench_fuzz_suite_" + std::to_string(::getpid()));
    fs::create_directories(dir / "suites");
    std::error_code ec;
    fs::create_symlink(fs::path(PENDUBENCH_SOURCE_DIR) / "experiments/cases", dir / "cases", ec);
    return (dir / "suites/fuzz.toml").string();
  }();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const pendubench::Suite s = pendubench::LoadSuite(path);
    const long long runs = static_cast<long long>(s.instances.size()) * s.variants.size() * s.repetitions;
    if (runs < 1 || runs > pendubench::kMaxSuiteRuns) std::abort();
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
