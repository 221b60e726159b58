// DlibFaceDetector: see dlib_face_detector.h.
#include "myoface/platform/input/dlib_face_detector.h"

#include <algorithm>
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

  // Area-average downscale by an integer factor into the corner of `small`, then run the
  // HOG detector on a view of that corner. Leaves the detections sorted, highest first.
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
    detector(img, detections, threshold);
    std::sort(detections.begin(), detections.end(),
              [](const dlib::rect_detection& a, const dlib::rect_detection& b) {
                return a.detection_confidence > b.detection_confidence;
              });
    *factor_out = f;
    return static_cast<int>(detections.size());
  }
};

DlibFaceDetector::DlibFaceDetector() : impl_(std::make_unique<Impl>()) {}
DlibFaceDetector::~DlibFaceDetector() = default;

Status DlibFaceDetector::Init(int max_width, int max_height, int detect_max_width, double threshold) {
  Impl& m = *impl_;
  m.ready = false;
  if (max_width <= 0 || max_height <= 0) {
    return Status::Error(StatusCode::kInvalidArgument, "dlib detector: max size %dx%d",
                         max_width, max_height);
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
  if (!m.ready) return Status::Error(StatusCode::kInvalidArgument, "dlib face detector: Init() first");
  if (frame.empty() || frame.stride_bytes < frame.width) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "dlib detector: frame %llu is empty or has stride %d < width %d",
                         static_cast<unsigned long long>(frame.frame), frame.stride_bytes,
                         frame.width);
  }
  if (frame.width > m.max_width || frame.height > m.max_height) {
    return Status::Error(StatusCode::kOutOfMemory,
                         "dlib detector: frame %llu is %dx%d, larger than the %dx%d given to Init()",
                         static_cast<unsigned long long>(frame.frame), frame.width, frame.height,
                         m.max_width, m.max_height);
  }
  return Status::Ok();
}

Status DlibFaceDetector::DetectFaces(const GrayView& frame, FaceBox* boxes, float* scores,
                                     int capacity, int* count) {
  Impl& m = *impl_;
  *count = 0;
  MYOFACE_RETURN_IF_ERROR(CheckFrame(frame));
  int f = 1;
  const int n = std::min(m.Detections(frame, &f), std::max(0, capacity));
  for (int i = 0; i < n; ++i) {
    const dlib::rect_detection& d = m.detections[static_cast<size_t>(i)];
    boxes[i].left = static_cast<float>(d.rect.left() * f);
    boxes[i].top = static_cast<float>(d.rect.top() * f);
    boxes[i].width = static_cast<float>(d.rect.width() * f);
    boxes[i].height = static_cast<float>(d.rect.height() * f);
    scores[i] = static_cast<float>(d.detection_confidence);
  }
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

void DlibFaceDetector::set_threshold(double threshold) { impl_->threshold = threshold; }

}  // namespace myoface::platform
