// Camera source stand-in for builds without libcamera (MYOFACE_WITH_LIBCAMERA=OFF): the
// factory still exists so callers need no #ifdef; Open() explains what is missing.
#include "myoface/platform/input/camera_source.h"

namespace myoface::platform {
namespace {

class AbsentCameraSource final : public FrameSource {
 public:
  Status Open() override {
    return Status::Error(StatusCode::kUnavailable,
                         "this myoface was built without libcamera (MYOFACE_WITH_LIBCAMERA=OFF)");
  }
  FrameResult Next(GrayView*, Status* why) override {
    if (why) *why = Open();
    return FrameResult::kFatal;
  }
  void Close() override {}
  const char* Describe() const override { return "camera (not built in)"; }
};

}  // namespace

std::unique_ptr<FrameSource> MakeCameraSource(const CameraSourceOptions&) {
  return std::make_unique<AbsentCameraSource>();
}

bool CameraSupportBuiltIn() { return false; }

Status ListCameras(std::vector<CameraInfo>* out) {
  out->clear();
  return Status::Error(StatusCode::kUnavailable,
                       "this myoface was built without libcamera (MYOFACE_WITH_LIBCAMERA=OFF)");
}

}  // namespace myoface::platform
