#include "eval_real_photos.h"

#include <fstream>
#include <sstream>

#include "myoface/platform/input/dlib_landmark_detector.h"
#include "myoface/platform/input/frame_source_factory.h"
#include "myoface/platform/input/landmark_csv.h"

namespace myoface::cli::eval_real {

int ClassIndex(const std::string& name) {
  for (int i = 0; i < kNumClasses; ++i) {
    if (name == kClasses[i]) return i;
  }
  return -1;
}

namespace {

bool IsImage(const std::string& path) {
  const std::string ext = path.substr(path.find_last_of('.') + 1);
  return ext == "png" || ext == "jpg" || ext == "jpeg" || ext == "pgm" || ext == "ppm" ||
         ext == "tiff" || ext == "tif" || ext == "bmp";
}

Status ReadLandmarkFile(const std::string& path, Landmarks* out) {
  myoface::platform::LandmarkCsvSource csv(path);
  MYOFACE_RETURN_IF_ERROR(csv.Open());
  Status why;
  for (;;) {
    const myoface::FrameResult r = csv.Next(out, &why);
    if (r == myoface::FrameResult::kFrame && out->success) return Status::Ok();
    if (r == myoface::FrameResult::kEnd || r == myoface::FrameResult::kFatal) break;
  }
  return Status::Error(myoface::StatusCode::kInvalidArgument, "%s: no row with a face%s%s",
                       path.c_str(), why.ok() ? "" : ": ", why.ok() ? "" : why.message());
}

Status DetectInImage(const std::string& path, const std::string& model, Landmarks* out) {
  myoface::platform::FrameSourceOptions fo;
  auto source = myoface::platform::MakeFrameSource(path, fo);
  if (!source) {
    return Status::Error(myoface::StatusCode::kUnavailable, "%s: cannot read images in this build",
                         path.c_str());
  }
  MYOFACE_RETURN_IF_ERROR(source->Open());
  myoface::platform::DlibDetectorOptions d;
  d.model_path = model;
  myoface::platform::DlibLandmarkDetector detector(d);
  MYOFACE_RETURN_IF_ERROR(detector.Init(fo.max_width, fo.max_height));
  myoface::GrayView view;
  Status why;
  if (source->Next(&view, &why) != myoface::FrameResult::kFrame) {
    return Status::Error(myoface::StatusCode::kInvalidArgument, "%s: no frame: %s", path.c_str(),
                         why.message());
  }
  MYOFACE_RETURN_IF_ERROR(detector.Detect(view, out));
  if (!out->success) {
    return Status::Error(myoface::StatusCode::kInvalidArgument, "%s: dlib found no face",
                         path.c_str());
  }
  return Status::Ok();
}

}  // namespace

Status ReadPhotos(const Options& o, std::vector<Photo>* photos) {
  const std::string labels = o.labels.empty() ? o.dir + "/labels.csv" : o.labels;
  std::ifstream in(labels);
  if (!in) {
    return Status::Error(myoface::StatusCode::kNotFound, "cannot open %s", labels.c_str());
  }
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || (number == 1 && line.rfind("file,", 0) == 0)) continue;
    std::stringstream ss(line);
    Photo p;
    if (!std::getline(ss, p.file, ',') || !std::getline(ss, p.subject, ',') ||
        !std::getline(ss, p.expression, ',') || p.file.empty() || p.subject.empty()) {
      return Status::Error(myoface::StatusCode::kInvalidArgument,
                           "%s:%d: want file,subject,expression", labels.c_str(), number);
    }
    if (ClassIndex(p.expression) < 0) {
      return Status::Error(myoface::StatusCode::kInvalidArgument,
                           "%s:%d: expression \"%s\" is not one of neutral, happiness, sadness, "
                           "surprise, anger, disgust, fear",
                           labels.c_str(), number, p.expression.c_str());
    }
    const std::string path = o.dir + "/" + p.file;
    MYOFACE_RETURN_IF_ERROR(IsImage(path) ? DetectInImage(path, o.dlib_model, &p.lm)
                                          : ReadLandmarkFile(path, &p.lm));
    photos->push_back(p);
  }
  if (photos->empty()) {
    return Status::Error(myoface::StatusCode::kInvalidArgument, "%s lists no photos",
                         labels.c_str());
  }
  return Status::Ok();
}

}  // namespace myoface::cli::eval_real
