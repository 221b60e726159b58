// DlibFaceDetector: see dlib_face_detector.h.
#include "myoface/platform/input/dlib_face_detector.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>

#include "dlib_gray_view_image.h"

namespace myoface::platform {

struct DlibFaceDetector::Impl {
  dlib::frontal_face_detector detector;
  dlib::array2d<unsigned char> small;            // detection image, sized at Init()
  std::vector<dlib::rect_detection> detections;  // capacity reserved at Init()
  int max_width = 0, max_height = 0;
  int detect_max_width = 0;
  double threshold = 0;
  bool ready = false;

  int DownscaleFactor(int width) const {
    if (detect_max_width <= 0 || width <= detect_max_width) return 1;
    return (width + detect_max_width - 1) / detect_max_width;
  }

  // Area-average downscale of the region (x0, y0, w, h) of `frame` by an integer factor
  // into the corner of `small`, then run the HOG detector on a view of that corner.
  // Leaves the detections sorted, highest first, in the downscaled region's pixels.
  int Detections(const GrayView& frame, int x0, int y0, int rw, int rh, int f) {
    const int w = rw / f, h = rh / f;
    for (int r = 0; r < h; ++r) {
      unsigned char* dst = &small[r][0];
      for (int c = 0; c < w; ++c) {
        unsigned sum = 0;
        for (int dr = 0; dr < f; ++dr) {
          const uint8_t* src =
              frame.data + static_cast<size_t>(y0 + r * f + dr) * frame.stride_bytes + x0 + c * f;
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
    detector(img, detections, threshold);
    std::sort(detections.begin(), detections.end(),
              [](const dlib::rect_detection& a, const dlib::rect_detection& b) {
                return a.detection_confidence > b.detection_confidence;
              });
    return static_cast<int>(detections.size());
  }

  // Copies up to `capacity` detections out, scaled by f and offset by (x0, y0).
  int Report(int n, int x0, int y0, int f, FaceBox* boxes, float* scores, int capacity) const {
    n = std::min(n, std::max(0, capacity));
    for (int i = 0; i < n; ++i) {
      const dlib::rect_detection& d = detections[static_cast<size_t>(i)];
      boxes[i].left = static_cast<float>(x0 + d.rect.left() * f);
      boxes[i].top = static_cast<float>(y0 + d.rect.top() * f);
      boxes[i].width = static_cast<float>(d.rect.width() * f);
      boxes[i].height = static_cast<float>(d.rect.height() * f);
      scores[i] = static_cast<float>(d.detection_confidence);
    }
    return n;
  }
};

DlibFaceDetector::DlibFaceDetector() : impl_(std::make_unique<Impl>()) {}
DlibFaceDetector::~DlibFaceDetector() = default;

Status DlibFaceDetector::Init(int max_width, int max_height, int detect_max_width,
                              double threshold) {
  Impl& m = *impl_;
  m.ready = false;
  if (max_width <= 0 || max_height <= 0) {
    return Status::Error(StatusCode::kInvalidArgument, "dlib detector: max size %dx%d", max_width,
                         max_height);
  }
  m.detector = dlib::get_frontal_face_detector();
  m.max_width = max_width;
  m.max_height = max_height;
  m.detect_max_width = detect_max_width;
  m.threshold = threshold;
  // The detection image lives in the top-left corner of one full-size buffer, so no frame
  // size (and no downscale factor) ever makes dlib reallocate it.
  m.small.set_size(max_height, max_width);
  m.detections.reserve(64);
  m.ready = true;
  return Status::Ok();
}

Status DlibFaceDetector::CheckFrame(const GrayView& frame) const {
  const Impl& m = *impl_;
  if (!m.ready)
    return Status::Error(StatusCode::kInvalidArgument, "dlib face detector: Init() first");
  if (frame.empty() || frame.stride_bytes < frame.width) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "dlib detector: frame %llu is empty or has stride %d < width %d",
                         static_cast<unsigned long long>(frame.frame), frame.stride_bytes,
                         frame.width);
  }
  if (frame.width > m.max_width || frame.height > m.max_height) {
    return Status::Error(
        StatusCode::kOutOfMemory,
        "dlib detector: frame %llu is %dx%d, larger than the %dx%d given to Init()",
        static_cast<unsigned long long>(frame.frame), frame.width, frame.height, m.max_width,
        m.max_height);
  }
  return Status::Ok();
}

Status DlibFaceDetector::DetectFaces(const GrayView& frame, FaceBox* boxes, float* scores,
                                     int capacity, int* count) {
  Impl& m = *impl_;
  *count = 0;
  MYOFACE_RETURN_IF_ERROR(CheckFrame(frame));
  const int f = m.DownscaleFactor(frame.width);
  const int n = m.Report(m.Detections(frame, 0, 0, frame.width, frame.height, f), 0, 0, f, boxes,
                         scores, capacity);
  *count = n;
  return Status::Ok();
}

Status DlibFaceDetector::DetectPrimary(const GrayView& frame, FaceDetection* out) {
  *out = FaceDetection{};
  int n = 0;
  MYOFACE_RETURN_IF_ERROR(DetectFaces(frame, &out->box, &out->score, 1, &n));
  out->found = n > 0;
  out->frame = frame.frame;
  out->width = frame.width;
  out->height = frame.height;
  out->digest = FrameDigest(frame);
  return Status::Ok();
}

Status DlibFaceDetector::DetectFacesNear(const GrayView& frame, const FaceBox& last, FaceBox* boxes,
                                         float* scores, int capacity, int* count) {
  Impl& m = *impl_;
  *count = 0;
  MYOFACE_RETURN_IF_ERROR(CheckFrame(frame));
  const float side = std::max(last.width, last.height);
  if (!(side > 0) || !std::isfinite(last.left) || !std::isfinite(last.top)) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "dlib detector: no last face to search near");
  }
  // The neighbourhood: kNeighbourhoodSides face sides around the last face's centre,
  // clipped to the frame, at one scale (the HOG pyramid inside dlib covers faces from the
  // window's 80 px up to the region's size).
  const float cx = last.left + 0.5f * last.width, cy = last.top + 0.5f * last.height;
  const float half = 0.5f * kNeighbourhoodSides * side;
  const int x0 = std::max(0, static_cast<int>(std::floor(cx - half)));
  const int y0 = std::max(0, static_cast<int>(std::floor(cy - half)));
  const int x1 = std::min(frame.width, static_cast<int>(std::ceil(cx + half)));
  const int y1 = std::min(frame.height, static_cast<int>(std::ceil(cy + half)));
  const int f = std::max(1, static_cast<int>(side / kNeighbourhoodFacePx));
  if ((x1 - x0) / f < kHogWindowPx || (y1 - y0) / f < kHogWindowPx)
    return Status::Ok();  // off the frame
  *count = m.Report(m.Detections(frame, x0, y0, x1 - x0, y1 - y0, f), x0, y0, f, boxes, scores,
                    capacity);
  return Status::Ok();
}

void DlibFaceDetector::set_threshold(double threshold) { impl_->threshold = threshold; }

}  // namespace myoface::platform
