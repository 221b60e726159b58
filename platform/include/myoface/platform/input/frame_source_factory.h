#pragma once
// MakeFrameSource: one string chooses the source, so every command accepts the same
// --input syntax:
//   camera            the first libcamera camera
//   camera:N          camera number N (as `myoface cameras` lists them)
//   camera:ID         the camera with libcamera id ID (anything that is not a number)
//   clip.y4m | -      a Y4M file, or Y4M on standard input
//   anything else     still images: a file, a directory, or a glob ("shots/*.png")
#include <memory>
#include <string>

#include "myoface/platform/input/camera_source.h"
#include "myoface/runtime/frame_source.h"

namespace myoface::platform {

/// Sizes and camera settings shared by all sources.
struct FrameSourceOptions {
  int max_width = 1920;  ///< Largest frame any source may produce (buffers sized for it).
  int max_height = 1080;
  int width = 640;  ///< Camera only: requested size and rate.
  int height = 480;
  double fps = 30.0;
  bool loop = false;  ///< Files only: start again at the end.
};

/// Creates (does not open) the source named by `spec`.
std::unique_ptr<FrameSource> MakeFrameSource(const std::string& spec,
                                             const FrameSourceOptions& options);

/// True when `spec` names a camera ("camera" or "camera:...").
bool IsCameraSpec(const std::string& spec);

/// Camera numbers `camera:N` / `--camera N` may give (libcamera lists far fewer).
constexpr int kMaxCameraIndex = 255;

/// Checks the part after "camera:" (or a --camera value): a number must be
/// 0..kMaxCameraIndex (a longer number is an error, not an overflow); anything else is
/// a libcamera id, passed on as it is.
Status CheckCameraName(const std::string& which);

}  // namespace myoface::platform
