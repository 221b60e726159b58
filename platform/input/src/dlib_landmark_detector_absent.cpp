// DlibLandmarkDetector and DlibFaceDetector stand-ins for builds without dlib
// (MYOFACE_WITH_DLIB=OFF): the class exists so callers need no #ifdef; Init() explains what is
// missing.
#include "myoface/platform/input/dlib_landmark_detector.h"

namespace myoface::platform {
namespace {
Status NotBuilt() {
  return Status::Error(StatusCode::kUnavailable,
                       "this myoface was built without dlib (MYOFACE_WITH_DLIB=OFF)");
}
}  // namespace

struct DlibLandmarkDetector::Impl {
  DlibDetectorStats stats;
};

DlibLandmarkDetector::DlibLandmarkDetector(DlibDetectorOptions) : impl_(std::make_unique<Impl>()) {}
DlibLandmarkDetector::~DlibLandmarkDetector() = default;
Status DlibLandmarkDetector::Init(int, int) { return NotBuilt(); }
Status DlibLandmarkDetector::Detect(const GrayView&, Landmarks*) { return NotBuilt(); }
void DlibLandmarkDetector::Reset() {}
Status DlibLandmarkDetector::DetectFaces(const GrayView&, FaceBox*, float*, int, int* count) {
  *count = 0;
  return NotBuilt();
}
Status DlibLandmarkDetector::PredictInBox(const GrayView&, const FaceBox&, Landmarks*) {
  return NotBuilt();
}
const DlibDetectorStats& DlibLandmarkDetector::stats() const { return impl_->stats; }
double DlibLandmarkDetector::model_load_seconds() const { return 0; }
bool DlibLandmarkDetector::background_detection() const { return false; }
void DlibLandmarkDetector::set_detect_threshold(double) {}
void DlibLandmarkDetector::set_redetect_every(int) {}
void DlibLandmarkDetector::set_detection_ahead(DetectionAhead*) {}
void DlibLandmarkDetector::WaitForSearch() {}
void DlibLandmarkDetector::attach_detection_ahead(DetectionAhead*) {}
void DlibLandmarkDetector::BeginPipelinedRun(uint64_t) {}
void DlibLandmarkDetector::EndPipelinedRun() {}
uint64_t DlibLandmarkDetector::detections() const { return 0; }
uint64_t DlibLandmarkDetector::detections_ahead() const { return 0; }
void DlibLandmarkDetector::PrintSummary(std::FILE*) const {}
float DlibLandmarkDetector::last_appearance_correlation() const { return 0.0f; }
bool DlibSupportBuiltIn() { return false; }

struct DlibFaceDetector::Impl {};
DlibFaceDetector::DlibFaceDetector() : impl_(std::make_unique<Impl>()) {}
DlibFaceDetector::~DlibFaceDetector() = default;
Status DlibFaceDetector::Init(int, int, int, double) { return NotBuilt(); }
Status DlibFaceDetector::DetectFaces(const GrayView&, FaceBox*, float*, int, int* count) {
  *count = 0;
  return NotBuilt();
}
Status DlibFaceDetector::DetectPrimary(const GrayView&, FaceDetection* out) {
  *out = FaceDetection{};
  return NotBuilt();
}
Status DlibFaceDetector::CheckFrame(const GrayView&) const { return NotBuilt(); }
void DlibFaceDetector::set_threshold(double) {}

}  // namespace myoface::platform
