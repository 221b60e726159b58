// myoface-rigc: compiles a rig JSON into a .myo blob. The build runs it to embed the
// default rig (runtime/default_rig); `myoface compile` is the user-facing equivalent.
// It takes no option library on purpose, so it stays a tiny host tool that a cross build
// can compile for the build machine alone.
//   myoface-rigc RIG.json -o OUT.myo [--depfile OUT.d]
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "myoface/rigc/rig_file.h"
#include "myoface/rigc/rig_json.h"
#include "myoface/runtime/rig_compiler.h"

namespace {

int Usage() {
  std::fprintf(stderr, "usage: myoface-rigc RIG.json -o OUT.myo [--depfile OUT.d]\n");
  return 2;
}

// Make-style depfile so the build recompiles the blob when the JSON or its OBJ changes.
std::string Escaped(const std::string& path) {
  std::string out;
  for (char c : path) {
    if (c == ' ' || c == '#' || c == '\\') out += '\\';
    if (c == '$') out += '$';
    out += c;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string input, output, depfile;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "-o") == 0 && i + 1 < argc)
      output = argv[++i];
    else if (std::strcmp(argv[i], "--depfile") == 0 && i + 1 < argc)
      depfile = argv[++i];
    else if (argv[i][0] != '-' && input.empty())
      input = argv[i];
    else
      return Usage();
  }
  if (input.empty() || output.empty()) return Usage();

  myoface::RigSource source;
  std::vector<std::string> files;
  myoface::Status st = myoface::rigc::LoadRigJson(input, &source, &files);
  std::vector<uint8_t> blob;
  if (st.ok()) st = myoface::CompileRig(source, &blob);
  if (st.ok()) st = myoface::rigc::WriteFileBytes(output, blob.data(), blob.size());
  if (st.ok() && !depfile.empty()) {
    std::string text = Escaped(output) + ":";
    for (const auto& f : files) text += " " + Escaped(f);
    text += "\n";
    st = myoface::rigc::WriteFileBytes(depfile, text.data(), text.size());
  }
  if (!st.ok()) {
    std::fprintf(stderr, "myoface-rigc: %s\n", st.message());
    return 1;
  }
  std::printf("myoface-rigc: %s -> %s (%zu bytes, %zu vertices, %zu muscles)\n", input.c_str(),
              output.c_str(), blob.size(), source.vertices.size(), source.muscles.size());
  return 0;
}
