// MakeFrameSource: --input string -> FrameSource. See frame_source_factory.h.
#include "myoface/platform/input/frame_source_factory.h"

#include <cctype>
#include <cstdlib>

#include "myoface/platform/input/image_source.h"
#include "myoface/platform/input/y4m_source.h"

namespace myoface::platform {
namespace {

bool EndsWith(const std::string& s, const char* suffix) {
  const std::string t(suffix);
  if (s.size() < t.size()) return false;
  for (size_t i = 0; i < t.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(s[s.size() - t.size() + i])) != t[i]) return false;
  }
  return true;
}

// True when `which` is all digits (a camera number rather than a libcamera id).
bool IsNumber(const std::string& which) {
  bool numeric = !which.empty();
  for (char c : which) numeric = numeric && std::isdigit(static_cast<unsigned char>(c));
  return numeric;
}

}  // namespace

Status CheckCameraName(const std::string& which) {
  if (!IsNumber(which)) return Status::Ok();
  // Digit by digit with a bound: std::stoi threw std::out_of_range (abort) on
  // "99999999999999999999".
  long value = 0;
  for (char c : which) {
    value = value * 10 + (c - '0');
    if (value > kMaxCameraIndex) {
      return Status::Error(StatusCode::kInvalidArgument, "camera number %s: must be 0..%d",
                           which.c_str(), kMaxCameraIndex);
    }
  }
  return Status::Ok();
}

bool IsCameraSpec(const std::string& spec) {
  return spec == "camera" || spec.rfind("camera:", 0) == 0;
}

std::unique_ptr<FrameSource> MakeFrameSource(const std::string& spec,
                                             const FrameSourceOptions& options) {
  if (IsCameraSpec(spec)) {
    CameraSourceOptions camera;
    const std::string which = spec.size() > 7 ? spec.substr(7) : "";
    if (IsNumber(which) && CheckCameraName(which).ok()) {
      camera.camera_index = std::atoi(which.c_str());  // 0..kMaxCameraIndex: cannot overflow
    } else {  // an id, or a number too large for any camera: Open() says none has that id
      camera.camera_id = which;
    }
    camera.width = options.width;
    camera.height = options.height;
    camera.fps = options.fps;
    camera.max_width = options.max_width;
    camera.max_height = options.max_height;
    return MakeCameraSource(camera);
  }
  if (spec == "-" || EndsWith(spec, ".y4m")) {
    Y4mSourceOptions y4m;
    y4m.max_width = options.max_width;
    y4m.max_height = options.max_height;
    y4m.loop = options.loop;
    return std::make_unique<Y4mSource>(spec, y4m);
  }
  ImageSourceOptions images;
  images.max_width = options.max_width;
  images.max_height = options.max_height;
  images.loop = options.loop;
  return std::make_unique<ImageSource>(spec, images);
}

}  // namespace myoface::platform
