#include "myoface/runtime/rig_compiler.h"

namespace myoface {
Status CompileRig(const RigSource&, std::vector<uint8_t>* out) {
  out->clear();
  return Status::Error(StatusCode::kInternal, "CompileRig: not implemented yet");
}
}  // namespace myoface
