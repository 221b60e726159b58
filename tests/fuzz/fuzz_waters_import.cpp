// Fuzz target: the Parke–Waters importer. The input holds the four files separated by
// the line "@@@" (faceline.dat, index.dat, muscle.dat, expression-macros.dat; missing
// parts are empty files), written to the scratch dir that ImportWaters reads.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_input_file.h"
#include "myoface/rigc/waters_import.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  static const char* const kNames[4] = {"faceline.dat", "index.dat", "muscle.dat",
                                        "expression-macros.dat"};
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::size_t begin = 0;
  for (int i = 0; i < 4; ++i) {
    std::size_t end = text.find("\n@@@\n", begin);
    if (end == std::string::npos || i == 3) end = text.size();
    const std::size_t from = begin < text.size() ? begin : text.size();
    const std::size_t to = end > from ? end : from;
    myoface::fuzz::WriteInputFile(kNames[i], reinterpret_cast<const uint8_t*>(text.data()) + from,
                                  to - from);
    begin = end + 5;
  }
  myoface::RigSource source;
  (void)myoface::rigc::ImportWaters(myoface::fuzz::ScratchDir(), &source);
  return 0;
}
