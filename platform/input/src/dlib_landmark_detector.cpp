// DlibLandmarkDetector: the only file that includes dlib. See dlib_landmark_detector.h.
#include "myoface/platform/input/dlib_landmark_detector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/serialize.h>

namespace myoface::platform {
namespace {

// A GrayView as a dlib generic image (read-only), so the shape predictor reads the frame
// in place instead of copying it into a dlib::array2d.
struct GrayViewImage {
  const GrayView* view;
};
inline long num_rows(const GrayViewImage& img) { return img.view->height; }
inline long num_columns(const GrayViewImage& img) { return img.view->width; }
inline const void* image_data(const GrayViewImage& img) { return img.view->data; }
inline long width_step(const GrayViewImage& img) { return img.view->stride_bytes; }

}  // namespace
}  // namespace myoface::platform

namespace dlib {
template <>
struct image_traits<myoface::platform::GrayViewImage> {
  typedef unsigned char pixel_type;
};
}  // namespace dlib

namespace myoface::platform {
namespace {

constexpr int kPoints = 68;

// Centroid and RMS radius of a shape: a similarity-invariant position and size.
struct ShapeFrame {
  float cx = 0, cy = 0, scale = 0;
};

ShapeFrame FrameOf(const float* x, const float* y, int n) {
  ShapeFrame f;
  for (int i = 0; i < n; ++i) {
    f.cx += x[i];
    f.cy += y[i];
  }
  f.cx /= static_cast<float>(n);
  f.cy /= static_cast<float>(n);
  float sq = 0;
  for (int i = 0; i < n; ++i) sq += (x[i] - f.cx) * (x[i] - f.cx) + (y[i] - f.cy) * (y[i] - f.cy);
  f.scale = std::sqrt(sq / static_cast<float>(n));
  return f;
}

// RMS residual of the best similarity transform from shape a to shape b (Procrustes),
// relative to b's size.
float AlignedShapeError(const float* ax, const float* ay, const float* bx, const float* by, int n) {
  const ShapeFrame fa = FrameOf(ax, ay, n), fb = FrameOf(bx, by, n);
  if (fa.scale <= 0 || fb.scale <= 0) return std::numeric_limits<float>::infinity();
  double dot = 0, cross = 0, norm = 0;
  for (int i = 0; i < n; ++i) {
    const double px = ax[i] - fa.cx, py = ay[i] - fa.cy;
    const double qx = bx[i] - fb.cx, qy = by[i] - fb.cy;
    dot += px * qx + py * qy;
    cross += px * qy - py * qx;
    norm += px * px + py * py;
  }
  const double c = dot / norm, s = cross / norm;  // scaled rotation [c -s; s c]
  double err = 0;
  for (int i = 0; i < n; ++i) {
    const double px = ax[i] - fa.cx, py = ay[i] - fa.cy;
    const double ex = c * px - s * py - (bx[i] - fb.cx);
    const double ey = s * px + c * py - (by[i] - fb.cy);
    err += ex * ex + ey * ey;
  }
  return static_cast<float>(std::sqrt(err / n) / fb.scale);
}

}  // namespace

struct DlibLandmarkDetector::Impl {
  DlibDetectorOptions options;
  dlib::frontal_face_detector detector;
  dlib::shape_predictor predictor;
  bool ready = false;
  int max_width = 0, max_height = 0;
  dlib::array2d<unsigned char> small;            // detection image, sized at Init()
  std::vector<dlib::rect_detection> detections;  // capacity reserved at Init()
  DlibDetectorStats stats;

  // Tracking state.
  bool tracking = false;
  int frames_since_detection = 0;
  float prev_x[kPoints] = {}, prev_y[kPoints] = {};
  float ref_x[kPoints] = {}, ref_y[kPoints] = {};  // shape at the last detection
  float prev_scale = 0;
  // Detector box relative to the landmarks' ShapeFrame at the last detection.
  float box_dx = 0, box_dy = 0, box_w = 0, box_h = 0;

  Status CheckFrame(const GrayView& frame) const {
    if (!ready) return Status::Error(StatusCode::kInvalidArgument, "dlib detector: Init() first");
    if (frame.empty() || frame.stride_bytes < frame.width) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "dlib detector: frame %llu is empty or has stride %d < width %d",
                           static_cast<unsigned long long>(frame.frame), frame.stride_bytes,
                           frame.width);
    }
    if (frame.width > max_width || frame.height > max_height) {
      return Status::Error(StatusCode::kOutOfMemory,
                           "dlib detector: frame %llu is %dx%d, larger than the %dx%d given to Init()",
                           static_cast<unsigned long long>(frame.frame), frame.width, frame.height,
                           max_width, max_height);
    }
    return Status::Ok();
  }

  int DownscaleFactor(int width) const {
    if (options.detect_max_width <= 0 || width <= options.detect_max_width) return 1;
    return (width + options.detect_max_width - 1) / options.detect_max_width;
  }

  // Area-average downscale by an integer factor into the corner of `small`, then run the
  // HOG detector on a view of that corner. Returns the detections, highest score first.
  int Detections(const GrayView& frame, int* factor_out) {
    const int f = DownscaleFactor(frame.width);
    const int w = frame.width / f, h = frame.height / f;
    for (int r = 0; r < h; ++r) {
      unsigned char* dst = &small[r][0];
      for (int c = 0; c < w; ++c) {
        unsigned sum = 0;
        for (int dr = 0; dr < f; ++dr) {
          const uint8_t* src = frame.data + static_cast<size_t>(r * f + dr) * frame.stride_bytes + c * f;
          for (int dc = 0; dc < f; ++dc) sum += src[dc];
        }
        dst[c] = static_cast<unsigned char>(sum / static_cast<unsigned>(f * f));
      }
    }
    detections.clear();
    GrayView small_view;
    small_view.data = &small[0][0];
    small_view.width = w;
    small_view.height = h;
    small_view.stride_bytes = static_cast<int>(small.width_step());
    GrayViewImage img{&small_view};
    detector(img, detections, options.detect_threshold);
    std::sort(detections.begin(), detections.end(),
              [](const dlib::rect_detection& a, const dlib::rect_detection& b) {
                return a.detection_confidence > b.detection_confidence;
              });
    *factor_out = f;
    return static_cast<int>(detections.size());
  }

  void Predict(const GrayView& frame, const FaceBox& box, Landmarks* out) {
    const dlib::rectangle rect(static_cast<long>(std::lround(box.left)),
                               static_cast<long>(std::lround(box.top)),
                               static_cast<long>(std::lround(box.left + box.width - 1)),
                               static_cast<long>(std::lround(box.top + box.height - 1)));
    GrayViewImage img{&frame};
    const dlib::full_object_detection shape = predictor(img, rect);
    const int n = static_cast<int>(std::min<unsigned long>(shape.num_parts(), kMaxLandmarks));
    out->count = n;
    for (int i = 0; i < n; ++i) {
      const dlib::point p = shape.part(static_cast<unsigned long>(i));
      out->x_px[i] = static_cast<float>(p.x());
      out->y_px[i] = static_cast<float>(p.y());
      const bool inside = p.x() >= 0 && p.y() >= 0 && p.x() < frame.width && p.y() < frame.height;
      out->confidence[i] = inside ? 1.0f : 0.0f;
    }
    out->box = box;
    out->image_width = frame.width;
    out->image_height = frame.height;
    out->frame = frame.frame;
    out->time_s = frame.time_s;
  }

  FaceBox TrackedBox() const {
    const ShapeFrame f = FrameOf(prev_x, prev_y, kPoints);
    FaceBox b;
    b.width = box_w * f.scale;
    b.height = box_h * f.scale;
    b.left = f.cx + box_dx * f.scale - 0.5f * b.width;
    b.top = f.cy + box_dy * f.scale - 0.5f * b.height;
    return b;
  }

  void Remember(const Landmarks& lm, bool detected) {
    std::copy(lm.x_px, lm.x_px + kPoints, prev_x);
    std::copy(lm.y_px, lm.y_px + kPoints, prev_y);
    const ShapeFrame f = FrameOf(prev_x, prev_y, kPoints);
    prev_scale = f.scale;
    if (detected) {
      std::copy(prev_x, prev_x + kPoints, ref_x);
      std::copy(prev_y, prev_y + kPoints, ref_y);
      box_w = lm.box.width / f.scale;
      box_h = lm.box.height / f.scale;
      box_dx = (lm.box.left + 0.5f * lm.box.width - f.cx) / f.scale;
      box_dy = (lm.box.top + 0.5f * lm.box.height - f.cy) / f.scale;
      frames_since_detection = 0;
    }
    tracking = true;
  }
};

DlibLandmarkDetector::DlibLandmarkDetector(DlibDetectorOptions options)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
}

DlibLandmarkDetector::~DlibLandmarkDetector() = default;

Status DlibLandmarkDetector::Init(int max_width, int max_height) {
  Impl& m = *impl_;
  m.ready = false;
  if (max_width <= 0 || max_height <= 0) {
    return Status::Error(StatusCode::kInvalidArgument, "dlib detector: max size %dx%d",
                         max_width, max_height);
  }
  // dlib reports failures by exception; they stop here, as Status.
  try {
    dlib::deserialize(m.options.model_path) >> m.predictor;
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::kNotFound, "dlib shape predictor %s cannot be loaded: %s",
                         m.options.model_path.c_str(), e.what());
  }
  if (m.predictor.num_parts() != kPoints) {
    return Status::Error(StatusCode::kCorrupt,
                         "dlib shape predictor %s has %lu points; the iBUG-68 model is needed",
                         m.options.model_path.c_str(), m.predictor.num_parts());
  }
  m.detector = dlib::get_frontal_face_detector();
  m.max_width = max_width;
  m.max_height = max_height;
  // The detection image lives in the top-left corner of one full-size buffer, so no frame
  // size (and no downscale factor) ever makes dlib reallocate it.
  m.small.set_size(max_height, max_width);
  m.detections.reserve(64);
  m.stats = DlibDetectorStats{};
  m.tracking = false;
  m.ready = true;
  return Status::Ok();
}

Status DlibLandmarkDetector::DetectFaces(const GrayView& frame, FaceBox* boxes, float* scores,
                                         int capacity, int* count) {
  Impl& m = *impl_;
  MYOFACE_RETURN_IF_ERROR(m.CheckFrame(frame));
  int f = 1;
  const int n = std::min(m.Detections(frame, &f), capacity);
  for (int i = 0; i < n; ++i) {
    const dlib::rectangle& r = m.detections[static_cast<size_t>(i)].rect;
    boxes[i].left = static_cast<float>(r.left() * f);
    boxes[i].top = static_cast<float>(r.top() * f);
    boxes[i].width = static_cast<float>(r.width() * f);
    boxes[i].height = static_cast<float>(r.height() * f);
    scores[i] = static_cast<float>(m.detections[static_cast<size_t>(i)].detection_confidence);
  }
  *count = n;
  return Status::Ok();
}

Status DlibLandmarkDetector::PredictInBox(const GrayView& frame, const FaceBox& box,
                                          Landmarks* out) {
  Impl& m = *impl_;
  MYOFACE_RETURN_IF_ERROR(m.CheckFrame(frame));
  m.Predict(frame, box, out);
  out->success = true;
  out->tracked = false;
  out->detection_score = 0;
  return Status::Ok();
}

Status DlibLandmarkDetector::Detect(const GrayView& frame, Landmarks* out) {
  Impl& m = *impl_;
  MYOFACE_RETURN_IF_ERROR(m.CheckFrame(frame));
  ++m.stats.frames;
  const bool scheduled =
      m.options.redetect_every > 0 && m.frames_since_detection >= m.options.redetect_every;
  if (m.tracking && !scheduled) {
    const FaceBox box = m.TrackedBox();
    const float cx = box.left + 0.5f * box.width, cy = box.top + 0.5f * box.height;
    // "Left the frame": the box centre is outside, or less than half the box is inside.
    const float ix = std::max(0.0f, std::min(box.left + box.width, static_cast<float>(frame.width)) -
                                        std::max(box.left, 0.0f));
    const float iy = std::max(0.0f, std::min(box.top + box.height, static_cast<float>(frame.height)) -
                                        std::max(box.top, 0.0f));
    const bool inside = cx >= 0 && cy >= 0 && cx < frame.width && cy < frame.height &&
                        ix * iy >= 0.5f * box.width * box.height;
    if (!inside) {
      ++m.stats.left_frame;
    } else {
      m.Predict(frame, box, out);
      const ShapeFrame f = FrameOf(out->x_px, out->y_px, kPoints);
      const float error = AlignedShapeError(m.ref_x, m.ref_y, out->x_px, out->y_px, kPoints);
      const float scale_change = m.prev_scale > 0 ? std::fabs(f.scale / m.prev_scale - 1.0f) : 1.0f;
      if (error <= m.options.lost_shape_error && scale_change <= m.options.lost_scale_change) {
        out->success = true;
        out->tracked = true;
        m.Remember(*out, false);
        ++m.frames_since_detection;
        ++m.stats.tracked;
        return Status::Ok();
      }
      ++m.stats.lost;
    }
  }
  // Full detection.
  ++m.stats.detections;
  int factor = 1;
  const int n = m.Detections(frame, &factor);
  if (n == 0) {
    ++m.stats.no_face;
    m.tracking = false;
    out->count = kPoints;
    for (int i = 0; i < kPoints; ++i) {
      out->x_px[i] = out->y_px[i] = std::numeric_limits<float>::quiet_NaN();
      out->confidence[i] = 0.0f;
    }
    out->success = false;
    out->tracked = false;
    out->detection_score = 0;
    out->box = FaceBox{};
    out->image_width = frame.width;
    out->image_height = frame.height;
    out->frame = frame.frame;
    out->time_s = frame.time_s;
    return Status::Ok();
  }
  const dlib::rect_detection& best = m.detections[0];  // sorted by score, highest first
  FaceBox box;
  box.left = static_cast<float>(best.rect.left() * factor);
  box.top = static_cast<float>(best.rect.top() * factor);
  box.width = static_cast<float>(best.rect.width() * factor);
  box.height = static_cast<float>(best.rect.height() * factor);
  m.Predict(frame, box, out);
  out->success = true;
  out->tracked = false;
  out->detection_score = static_cast<float>(best.detection_confidence);
  m.Remember(*out, true);
  return Status::Ok();
}

void DlibLandmarkDetector::Reset() { impl_->tracking = false; }

const DlibDetectorStats& DlibLandmarkDetector::stats() const { return impl_->stats; }

void DlibLandmarkDetector::set_detect_threshold(double threshold) {
  impl_->options.detect_threshold = threshold;
}

bool DlibSupportBuiltIn() { return true; }

}  // namespace myoface::platform
