// Camera frame layouts -> GrayView. See camera_frame.h.
#include "myoface/platform/input/camera_frame.h"

namespace myoface::platform {
namespace {

inline uint8_t Luma(unsigned r, unsigned g, unsigned b) {
  return static_cast<uint8_t>((77u * r + 150u * g + 29u * b) >> 8);
}

}  // namespace

const char* CameraPixelLayoutName(CameraPixelLayout layout) {
  switch (layout) {
    case CameraPixelLayout::kUnsupported:
      return "unsupported";
    case CameraPixelLayout::kY8:
      return "Y8";
    case CameraPixelLayout::kYuvPlanar:
      return "Y plane of YUV";
    case CameraPixelLayout::kYuyv:
      return "YUYV";
    case CameraPixelLayout::kUyvy:
      return "UYVY";
    case CameraPixelLayout::kBgr24:
      return "BGR24";
    case CameraPixelLayout::kRgb24:
      return "RGB24";
    case CameraPixelLayout::kBgrx32:
      return "BGRX32";
    case CameraPixelLayout::kRgbx32:
      return "RGBX32";
  }
  return "unknown";
}

bool IsZeroCopy(CameraPixelLayout layout) {
  return layout == CameraPixelLayout::kY8 || layout == CameraPixelLayout::kYuvPlanar;
}

int BytesPerPixel(CameraPixelLayout layout) {
  switch (layout) {
    case CameraPixelLayout::kY8:
    case CameraPixelLayout::kYuvPlanar:
      return 1;
    case CameraPixelLayout::kYuyv:
    case CameraPixelLayout::kUyvy:
      return 2;
    case CameraPixelLayout::kBgr24:
    case CameraPixelLayout::kRgb24:
      return 3;
    case CameraPixelLayout::kBgrx32:
    case CameraPixelLayout::kRgbx32:
      return 4;
    case CameraPixelLayout::kUnsupported:
      return 0;
  }
  return 0;
}

size_t ScratchBytes(const CameraFrameLayout& layout) {
  if (IsZeroCopy(layout.layout) || layout.width <= 0 || layout.height <= 0) return 0;
  return static_cast<size_t>(layout.width) * static_cast<size_t>(layout.height);
}

Status ValidateCameraLayout(const CameraFrameLayout& layout, int max_width, int max_height) {
  const int bpp = BytesPerPixel(layout.layout);
  if (bpp == 0) {
    return Status::Error(StatusCode::kUnavailable, "camera pixel format is not supported");
  }
  if (layout.width <= 0 || layout.height <= 0) {
    return Status::Error(StatusCode::kInvalidArgument, "camera frame size %dx%d is not positive",
                         layout.width, layout.height);
  }
  if (layout.width > max_width || layout.height > max_height) {
    return Status::Error(StatusCode::kOutOfMemory,
                         "camera frames are %dx%d, larger than the maximum %dx%d", layout.width,
                         layout.height, max_width, max_height);
  }
  if (layout.stride_bytes < layout.width * bpp) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "camera stride %d bytes is less than width %d x %d bytes per pixel (%s)",
                         layout.stride_bytes, layout.width, bpp,
                         CameraPixelLayoutName(layout.layout));
  }
  return Status::Ok();
}

Status GrayFromCameraPlane(const CameraFrameLayout& layout, const uint8_t* plane,
                           size_t plane_bytes, uint8_t* scratch, size_t scratch_bytes,
                           GrayView* out) {
  const int bpp = BytesPerPixel(layout.layout);
  if (bpp == 0 || plane == nullptr || layout.width <= 0 || layout.height <= 0) {
    return Status::Error(StatusCode::kInvalidArgument, "camera frame: bad layout or no data");
  }
  // The last row only needs width * bpp bytes, not a full stride (some drivers trim it).
  const size_t needed = static_cast<size_t>(layout.stride_bytes) * (layout.height - 1) +
                        static_cast<size_t>(layout.width) * bpp;
  if (plane_bytes < needed) {
    return Status::Error(StatusCode::kCorrupt,
                         "camera frame: plane 0 has %zu bytes, %dx%d %s at stride %d needs %zu",
                         plane_bytes, layout.width, layout.height,
                         CameraPixelLayoutName(layout.layout), layout.stride_bytes, needed);
  }
  if (IsZeroCopy(layout.layout)) {
    out->data = plane;
    out->width = layout.width;
    out->height = layout.height;
    out->stride_bytes = layout.stride_bytes;
    return Status::Ok();
  }
  const size_t pixels = static_cast<size_t>(layout.width) * layout.height;
  if (scratch == nullptr || scratch_bytes < pixels) {
    return Status::Error(StatusCode::kOutOfMemory,
                         "camera frame: scratch buffer %zu bytes, conversion needs %zu",
                         scratch_bytes, pixels);
  }
  const int w = layout.width;
  for (int r = 0; r < layout.height; ++r) {
    const uint8_t* src = plane + static_cast<size_t>(r) * layout.stride_bytes;
    uint8_t* dst = scratch + static_cast<size_t>(r) * w;
    switch (layout.layout) {
      case CameraPixelLayout::kYuyv:
        for (int c = 0; c < w; ++c) dst[c] = src[2 * c];
        break;
      case CameraPixelLayout::kUyvy:
        for (int c = 0; c < w; ++c) dst[c] = src[2 * c + 1];
        break;
      case CameraPixelLayout::kBgr24:
        for (int c = 0; c < w; ++c) dst[c] = Luma(src[3 * c + 2], src[3 * c + 1], src[3 * c]);
        break;
      case CameraPixelLayout::kRgb24:
        for (int c = 0; c < w; ++c) dst[c] = Luma(src[3 * c], src[3 * c + 1], src[3 * c + 2]);
        break;
      case CameraPixelLayout::kBgrx32:
        for (int c = 0; c < w; ++c) dst[c] = Luma(src[4 * c + 2], src[4 * c + 1], src[4 * c]);
        break;
      case CameraPixelLayout::kRgbx32:
        for (int c = 0; c < w; ++c) dst[c] = Luma(src[4 * c], src[4 * c + 1], src[4 * c + 2]);
        break;
      default:
        return Status::Error(StatusCode::kInternal, "camera frame: layout not handled");
    }
  }
  out->data = scratch;
  out->width = w;
  out->height = layout.height;
  out->stride_bytes = w;
  return Status::Ok();
}

}  // namespace myoface::platform
