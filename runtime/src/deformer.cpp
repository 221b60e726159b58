#include "myoface/runtime/deformer.h"

namespace myoface {
std::size_t Deformer::ArenaBytes(const Rig&) { return 0; }
Status Deformer::Init(const Rig&, Arena*) {
  return Status::Error(StatusCode::kInternal, "Deformer: not implemented yet");
}
Status Deformer::Deform(const float*, float*, float*) {
  return Status::Error(StatusCode::kInternal, "Deformer: not implemented yet");
}
void Deformer::ComputeNormals(const float*, float*) const {}
}  // namespace myoface
