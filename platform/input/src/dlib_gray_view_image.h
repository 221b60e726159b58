#pragma once
// A GrayView as a dlib generic image (read-only), so dlib's HOG detector and the shape
// predictor read a frame in place instead of copying it into a dlib::array2d. Private to
// the dlib translation units of platform/input.
#include <dlib/image_processing/generic_image.h>

#include "myoface/runtime/gray_view.h"

namespace myoface::platform {

struct GrayViewImage {
  const GrayView* view;
};
inline long num_rows(const GrayViewImage& img) { return img.view->height; }
inline long num_columns(const GrayViewImage& img) { return img.view->width; }
inline const void* image_data(const GrayViewImage& img) { return img.view->data; }
inline long width_step(const GrayViewImage& img) { return img.view->stride_bytes; }

}  // namespace myoface::platform

namespace dlib {
template <>
struct image_traits<myoface::platform::GrayViewImage> {
  typedef unsigned char pixel_type;
};
}  // namespace dlib
