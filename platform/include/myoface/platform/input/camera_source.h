#pragma once
// Camera frame source via libcamera (Raspberry Pi camera modules, USB/UVC webcams). This
// header never includes libcamera: the source is created by a factory, and listing cameras
// returns plain structs. Built only with MYOFACE_WITH_LIBCAMERA; otherwise the factory
// returns a source whose Open() says the component is not built in.
#include <memory>
#include <string>
#include <vector>

#include "myoface/core/status.h"
#include "myoface/runtime/frame_source.h"

namespace myoface::platform {

/// Which camera and how to configure it.
struct CameraSourceOptions {
  std::string camera_id;  ///< libcamera id; when empty, `camera_index` chooses.
  int camera_index = 0;   ///< Position in libcamera's (sorted) camera list.
  int width = 640;        ///< Requested size (the pipeline may adjust it; see Describe()).
  int height = 480;
  double fps = 30.0;     ///< Requested rate (FrameDurationLimits), 0 = camera default.
  int buffer_count = 4;  ///< Buffers allocated once at Open().
  int max_width = 1920;  ///< A configuration larger than this fails at Open().
  int max_height = 1080;
  int timeout_ms = 1000;  ///< Next() returns kRetry after waiting this long.
};

/// Creates the libcamera source (nothing is opened until Open()).
std::unique_ptr<FrameSource> MakeCameraSource(const CameraSourceOptions& options);

/// One stream format a camera offers for the viewfinder role.
struct CameraFormatInfo {
  std::string pixel_format;        ///< libcamera name ("NV12", "YUYV", "MJPEG", ...).
  bool usable = false;             ///< myoface can turn it into gray (see camera_frame.h).
  std::vector<std::string> sizes;  ///< "640x480", ...
};

/// What `myoface cameras` prints for one camera.
struct CameraInfo {
  int index = 0;
  std::string id;
  std::string model;  ///< properties::Model, or "" when unknown.
  std::vector<CameraFormatInfo> formats;
};

/// Starts a CameraManager and lists the cameras it sees. An empty list is not an error.
/// Only one CameraManager may exist per process: do not call while a camera source is open.
Status ListCameras(std::vector<CameraInfo>* out);

/// True when this build has the libcamera source.
bool CameraSupportBuiltIn();

}  // namespace myoface::platform
