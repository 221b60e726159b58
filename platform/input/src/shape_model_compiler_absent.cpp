// CompileShapeModel stand-in for builds without dlib (MYOFACE_WITH_DLIB=OFF): reading a
// dlib .dat needs dlib's deserialisation. Loading and running a .myl does not.
#include "myoface/platform/input/shape_model_compiler.h"

namespace myoface::platform {

Status CompileShapeModel(const std::string&, const ShapeModelCompileOptions&,
                         std::vector<uint8_t>* out, ShapeModelCompileReport* report) {
  out->clear();
  *report = ShapeModelCompileReport{};
  return Status::Error(
      StatusCode::kUnavailable,
      "compile-landmarks needs dlib; this myoface was built without it (MYOFACE_WITH_DLIB=OFF)");
}

Status WriteShapeModelFile(const std::string& path, const std::vector<uint8_t>&) {
  return Status::Error(StatusCode::kUnavailable, "%s: not written (built without dlib)",
                       path.c_str());
}

}  // namespace myoface::platform
