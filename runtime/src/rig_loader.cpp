#include "myoface/runtime/rig_loader.h"

namespace myoface {
Status RigArenaBytes(const void*, std::size_t, std::size_t* bytes) {
  *bytes = 0;
  return Status::Error(StatusCode::kInternal, "RigArenaBytes: not implemented yet");
}
Status LoadRig(const void*, std::size_t, Arena*, const Rig** out) {
  *out = nullptr;
  return Status::Error(StatusCode::kInternal, "LoadRig: not implemented yet");
}
}  // namespace myoface
