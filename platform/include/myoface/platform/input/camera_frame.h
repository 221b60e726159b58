#pragma once
// Camera frame layouts -> GrayView. The libcamera source maps its PixelFormat onto one of
// these layouts and hands the mapped plane here, so the conversion (and its bounds checks)
// is plain code, unit-tested with in-memory buffers, and never sees libcamera types.
//
// Y-plane formats (NV12/NV21, YUV420/YVU420, R8) are zero-copy: the view points into the
// camera buffer. Packed formats (YUYV, UYVY, 24/32-bit RGB) are converted into a scratch
// buffer sized at configure time.
#include <cstddef>
#include <cstdint>

#include "myoface/core/status.h"
#include "myoface/runtime/gray_view.h"

namespace myoface::platform {

/// Memory layout of the first plane of a camera frame (names give byte order in memory).
enum class CameraPixelLayout {
  kUnsupported,
  kY8,         ///< R8 / GREY: the plane is the gray image.
  kYuvPlanar,  ///< YUV420, YVU420, YUV422 planar, NV12, NV21, NV16: plane 0 is Y.
  kYuyv,       ///< Packed Y0 U Y1 V.
  kUyvy,       ///< Packed U Y0 V Y1.
  kBgr24,      ///< libcamera RGB888 (DRM little-endian): bytes B, G, R.
  kRgb24,      ///< libcamera BGR888: bytes R, G, B.
  kBgrx32,     ///< libcamera XRGB8888/ARGB8888: bytes B, G, R, X.
  kRgbx32,     ///< libcamera XBGR8888/ABGR8888: bytes R, G, B, X.
};

/// Short name of a layout ("Y plane", "YUYV", ...), for messages.
const char* CameraPixelLayoutName(CameraPixelLayout layout);

/// Geometry of a configured stream.
struct CameraFrameLayout {
  CameraPixelLayout layout = CameraPixelLayout::kUnsupported;
  int width = 0;
  int height = 0;
  int stride_bytes = 0;  ///< Bytes per row of plane 0.
};

/// True when the gray view can point straight into the camera buffer.
bool IsZeroCopy(CameraPixelLayout layout);

/// Bytes per pixel of plane 0 for the layout (1 for Y planes, 2 for YUYV, ...), 0 if unsupported.
int BytesPerPixel(CameraPixelLayout layout);

/// Scratch bytes the conversion needs (0 for zero-copy layouts, else width * height).
size_t ScratchBytes(const CameraFrameLayout& layout);

/// Checks a configured stream: supported layout, positive size within the maximum,
/// stride >= width * bytes per pixel.
Status ValidateCameraLayout(const CameraFrameLayout& layout, int max_width, int max_height);

/// Fills `out` (data/width/height/stride only) from plane 0 of one frame. `plane_bytes` is
/// the mapped length of plane 0, checked against stride * height so a short buffer is an
/// error rather than an out-of-bounds read. Gray from RGB uses (77 R + 150 G + 29 B) >> 8,
/// the same weights as stb_image, so a camera and a file of the same scene agree.
Status GrayFromCameraPlane(const CameraFrameLayout& layout, const uint8_t* plane,
                           size_t plane_bytes, uint8_t* scratch, size_t scratch_bytes,
                           GrayView* out);

}  // namespace myoface::platform
