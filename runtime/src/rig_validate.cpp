#include "myoface/runtime/rig_validate.h"

namespace myoface {
Status ValidateRigSource(const RigSource&) { return Status::Ok(); }
}  // namespace myoface
