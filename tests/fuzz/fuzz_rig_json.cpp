// Fuzz target: the rig JSON loader (ParseRigJson, then CompileRig + LoadRig on what it
// accepts, so a source the loader validated must compile and load). The origin is a
// file in the scratch dir, so a relative {"obj": ...} resolves there. Inputs naming
// /dev, /proc or /sys are skipped: an OBJ path like /dev/zero would make any file reader
// read forever, which is a property of reading a path the user gave, not a parser bug.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "fuzz_input_file.h"
#include "myoface/rigc/rig_json.h"
#include "myoface/runtime/arena.h"
#include "myoface/runtime/rig_compiler.h"
#include "myoface/runtime/rig_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (const char* bad : {"/dev", "/proc", "/sys"}) {
    if (text.find(bad) != std::string::npos) return 0;
  }
  // A small valid OBJ next to the JSON, for {"obj": "face.obj"}.
  static const char kObj[] =
      "v 0 0 0\nv 10 0 0\nv 0 10 0\nv 10 10 1\nv 5 5 3\nv 5 -5 1\nf 1 2 3\nf 2 4 3\nf 3 4 5\nf 1 6 "
      "2\n";
  (void)myoface::fuzz::WriteInputFile("face.obj", reinterpret_cast<const uint8_t*>(kObj),
                                      sizeof kObj - 1);
  const std::string origin = myoface::fuzz::ScratchDir() + "/rig.json";
  myoface::RigSource source;
  if (!myoface::rigc::ParseRigJson(text, origin, &source).ok()) return 0;
  std::vector<uint8_t> blob;
  if (!myoface::CompileRig(source, &blob).ok()) return 0;  // e.g. over a size limit
  std::size_t bytes = 0;
  if (!myoface::RigArenaBytes(blob.data(), blob.size(), &bytes).ok()) std::abort();
  std::vector<unsigned char> buffer(bytes + 64);
  myoface::Arena arena(buffer.data(), buffer.size());
  const myoface::Rig* rig = nullptr;
  if (!myoface::LoadRig(blob.data(), blob.size(), &arena, &rig).ok())
    std::abort();  // compiled => loads
  return 0;
}
