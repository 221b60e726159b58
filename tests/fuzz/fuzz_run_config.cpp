// Fuzz target: the TOML run configuration (LoadRunConfig, then ValidateRunOptions on what
// it accepts), through a scratch file.
#include <cstddef>
#include <cstdint>

#include "fuzz_input_file.h"
#include "run_options.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string path = myoface::fuzz::WriteInputFile("config.toml", data, size);
  myoface::run::RunOptions options;
  if (myoface::run::LoadRunConfig(path, &options).ok()) {
    (void)myoface::run::ValidateRunOptions(options);
  }
  return 0;
}
