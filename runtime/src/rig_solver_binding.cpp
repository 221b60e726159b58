#include "myoface/runtime/rig_solver_binding.h"

namespace myoface {
std::size_t RigSolverBinding::ArenaBytes(const Rig&) { return 0; }
Status RigSolverBinding::Init(const Rig&, Arena*, const RigSolverBindingOptions&) {
  return Status::Error(StatusCode::kInternal, "RigSolverBinding: not implemented yet");
}
void RigSolverBinding::Evaluate(const float*, float*, float*) const {}
void RigSolverBinding::EvaluateThunk(const void* ctx, const float* c, float* xyz, float* j) {
  static_cast<const RigSolverBinding*>(ctx)->Evaluate(c, xyz, j);
}
}  // namespace myoface
