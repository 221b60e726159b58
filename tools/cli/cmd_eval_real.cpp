// `myoface eval-real DIR`: how the solver reads real faces. DIR holds labelled photos or
// landmark files and a labels.csv (`file,subject,expression`; a file is a landmark CSV in
// the project's format, its first row used, or an image run through dlib). Each photo is
// solved on its own (no smoothing) in three neutral modes, each leave-one-photo-out:
//   single      the rig's neutral (what a stranger's single photo gives);
//   automatic   the neutral the solver estimates from the same person's other photos,
//               unlabelled (the least expressive of them, as on video);
//   calibrated  the person's own labelled neutral photos (CalibrateNeutral), the photo
//               itself left out.
// The expression weights are the fitted reading (expression_reading.h) re-fitted
// leave-one-person-out on the photos' reading features (each person read by a fit on the
// others plus synthetic people; --reading prototypes: the rig's prototype fit instead);
// --write-reading writes the same fit on every person as the compiled-in tables.
// Printed per mode: top-1 accuracy, neutral accuracy, the labelled expression's weight,
// the confusion matrix, and per expression the firing rate (normalised contraction >= a
// threshold) and mean of each muscle of its prototype. `--json` prints the same as JSON.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command.h"
#include "myoface/platform/input/dlib_landmark_detector.h"
#include "myoface/platform/input/frame_source_factory.h"
#include "myoface/platform/input/landmark_csv.h"
#include "myoface/runtime/arena.h"
#include "myoface/runtime/rig_solver_binding.h"
#include "myoface/solver/contraction_solver.h"
#include "myoface/solver/expression_reading.h"
#include "myoface/solver/expression_reading_fit.h"
#include "rig_loading.h"
#include "solver_overrides.h"

namespace {

using myoface::Landmarks;
using myoface::Status;
using Json = nlohmann::ordered_json;

struct Options {
  std::string dir;
  std::string labels;
  std::string rig;
  std::string modes = "single,automatic,calibrated";
  std::string dlib_model = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
  float fire = 0.1f;
  myoface::cli::SolverOverrides solver;  // --sparsity, --noise-cap, --expression-prior
  float intensity = -1.0f;
  bool fit_intensity = false;
  bool no_identity = false;
  bool no_temperature = false;
  // The temperature's floors (FitReadingTemperature): the intensity targets.
  float neutral_floor = 0.8f, expression_floor = 0.5f;
  bool json = false;
  std::string features;
  std::string reading = "fitted";
  // The fitted reading's model per mode ("" = the mode's default, ReadingChoiceFor).
  std::string reading_model;
  int synthetic = 6;
  std::string write_reading;
};

struct Photo {
  std::string file, subject, expression;
  Landmarks lm;
  bool synthetic = false;  // one of the rig's own faces (training only, never reported)
};

// The classes in the order the tables use; a prediction outside them is "other".
const char* const kClasses[] = {"neutral", "happiness", "sadness", "surprise",
                                "anger",   "disgust",   "fear"};
constexpr int kNumClasses = 7;

int ClassIndex(const std::string& name) {
  for (int i = 0; i < kNumClasses; ++i) {
    if (name == kClasses[i]) return i;
  }
  return -1;
}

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

/// One photo's reading in one mode.
struct PhotoResult {
  bool solved = false;
  int predicted = kNumClasses;    // class index, kNumClasses = other
  float label_weight = 0.0f;      // weight of the labelled expression (neutral: 1 - sum)
  float top_weight = 0.0f;        // weight of the class read
  std::vector<float> normalised;  // per muscle, fraction of the range from rest
  std::vector<float> features;    // ContractionSolver::ExpressionFeatures
  // The neutral the photo was solved with (null: the rig's), for the informed re-solve.
  std::shared_ptr<const myoface::PersonCalibration> calibration;
};

/// What one mode measured.
struct ModeResult {
  std::string mode;
  int photos = 0, correct = 0, neutral_photos = 0, neutral_correct = 0, unsolved = 0;
  int confusion[kNumClasses][kNumClasses + 1] = {};         // [label][prediction], last = other
  std::vector<float> true_weight[kNumClasses];              // the labelled expression's weight
  std::vector<float> right_weight[kNumClasses];             // its weight where read right
  std::vector<std::vector<float>> normalised[kNumClasses];  // per photo, per muscle
};

float Median(std::vector<float> v) {
  if (v.empty()) return 0.0f;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5f * (v[n / 2 - 1] + v[n / 2]);
}

class Evaluator {
 public:
  Status Init(const Options& o) {
    MYOFACE_RETURN_IF_ERROR(myoface::cli::LoadCommandRig(o.rig, &loaded_));
    const myoface::Rig& rig = *loaded_.rig();
    arena_bytes_.resize(myoface::RigSolverBinding::ArenaBytes(rig));
    arena_ = std::make_unique<myoface::Arena>(arena_bytes_.data(), arena_bytes_.size());
    MYOFACE_RETURN_IF_ERROR(binding_.Init(rig, arena_.get()));
    config_.smoothing.enabled = false;  // every photo on its own
    config_.auto_neutral = false;       // photos, not video: the modes set the neutral
    o.solver.ApplyTo(&config_);
    if (o.intensity > 0.0f) config_.expression_intensity = o.intensity;
    config_.identity = !o.no_identity;
    config_.fitted_expression_reading = o.reading != "prototypes";
    // The expression-informed prior reads the reading, which is re-fitted here leave-one-
    // person-out: the first pass (features, neutrals, the reading) solves with the plain
    // prior, and each held-out person's photos are solved again by `informed_` with the
    // reading fitted without them (Resolve). `informed` keeps --expression-prior's rate
    // (applied above); the plain solver has the prior off.
    myoface::SolverConfig informed = config_;
    informed_on_ = o.reading == "fitted" && informed.expression_prior < 1.0f;
    config_.expression_prior = 1.0f;
    MYOFACE_RETURN_IF_ERROR(solver_.Init(binding_.model(), config_));
    if (informed_on_) MYOFACE_RETURN_IF_ERROR(informed_.Init(binding_.model(), informed));
    const myoface::SolverModel& m = binding_.model();
    for (int c = 0; c < kNumClasses; ++c) class_expression_[c] = rig.FindExpression(kClasses[c]);
    for (int k = 0; k < m.num_muscles; ++k) {
      rest_.push_back(std::max(m.lo[k], std::min(m.hi[k], 0.0f)));
      hi_.push_back(m.hi[k]);
      lo_.push_back(m.lo[k]);
    }
    fire_ = o.fire;
    return Status::Ok();
  }

  /// Re-initialises the solver with another expression intensity.
  Status SetIntensity(float intensity) {
    config_.expression_intensity = intensity;
    return solver_.Init(binding_.model(), config_);
  }

  /// Whether the held-out people's photos are solved again with the informed prior.
  bool informed_on() const { return informed_on_; }

  /// Solves `held`'s photos again in `mode` with the expression-informed prior reading
  /// `table` (the reading fitted without them), with the neutral of the first pass; the
  /// contractions replace the first pass's, the reading (of the plain solve) stays.
  Status Resolve(const std::string& mode, const std::vector<Photo>& photos, const std::string& held,
                 const myoface::ExpressionReadingTable& table, std::vector<PhotoResult>* results) {
    auto set = std::make_unique<myoface::ExpressionReadingSet>();
    int class_expression[myoface::kReadingClasses];
    for (int c = 0; c < myoface::kReadingClasses; ++c) {
      class_expression[c] = c == 0 ? -1 : class_expression_[c];
    }
    MYOFACE_RETURN_IF_ERROR(
        myoface::MakeExpressionReadingKey(model(), class_expression, &set->key));
    for (myoface::ExpressionReadingTable& t : set->table) t = table;
    MYOFACE_RETURN_IF_ERROR(informed_.SetExpressionReading(set.get()));
    const int M = model().num_muscles;
    for (size_t i = 0; i < photos.size(); ++i) {
      PhotoResult& r = (*results)[i];
      if (photos[i].subject != held || !r.solved) continue;
      if (r.calibration) {
        MYOFACE_RETURN_IF_ERROR(informed_.SetCalibration(*r.calibration));
      } else {
        informed_.ClearCalibration();
      }
      informed_.Reset();
      myoface::FaceState st;
      if (!informed_.Solve(photos[i].lm, &st).ok() || !st.valid) {
        return Status::Error(myoface::StatusCode::kInternal,
                             "%s: solved with the plain prior but not the informed one (%s)",
                             photos[i].file.c_str(), mode.c_str());
      }
      for (int m = 0; m < M; ++m) r.normalised[m] = Normalised(m, st.contraction[m]);
    }
    informed_.ClearCalibration();
    return informed_.SetExpressionReading(nullptr);
  }
  float intensity() const { return config_.expression_intensity; }

  const myoface::Rig& rig() const { return *loaded_.rig(); }
  const myoface::SolverModel& model() const { return binding_.model(); }

  float Normalised(int m, float c) const {
    return std::max(0.0f, std::min(1.0f, (c - rest_[m]) / (hi_[m] - rest_[m])));
  }

  /// (c - rest) over the side of the range c is on: -1 .. 1.
  float SignedNormalised(int m, float c) const {
    const float side = c >= rest_[m] ? hi_[m] - rest_[m] : rest_[m] - lo_[m];
    return side > 0.0f ? (c - rest_[m]) / side : 0.0f;
  }

  /// Solves one photo cold with the solver's current calibration.
  bool SolveOne(const Landmarks& lm, myoface::FaceState* st) {
    solver_.Reset();
    return solver_.Solve(lm, st).ok() && st->valid;
  }

  /// Sets the neutral for `photo` in `mode` from the other photos of the same person.
  Status SetNeutral(const std::string& mode, const std::vector<Photo>& photos, size_t photo) {
    solver_.ClearCalibration();
    if (mode == "single") return Status::Ok();
    std::vector<Landmarks> frames;
    for (size_t j = 0; j < photos.size(); ++j) {
      if (j == photo || photos[j].subject != photos[photo].subject) continue;
      if (mode == "calibrated" && photos[j].expression != "neutral") continue;
      frames.push_back(photos[j].lm);
    }
    if (frames.empty()) {
      return Status::Error(myoface::StatusCode::kInvalidArgument,
                           "%s: no other %sphoto of %s for the %s neutral",
                           photos[photo].file.c_str(), mode == "calibrated" ? "neutral " : "",
                           photos[photo].subject.c_str(), mode.c_str());
    }
    myoface::PersonCalibration cal;
    if (mode == "automatic") {
      MYOFACE_RETURN_IF_ERROR(
          solver_.EstimateNeutral(frames.data(), static_cast<int>(frames.size()), &cal));
    } else {
      MYOFACE_RETURN_IF_ERROR(
          solver_.CalibrateNeutral(frames.data(), static_cast<int>(frames.size()), &cal));
    }
    return solver_.SetCalibration(cal);
  }

  Status Run(const std::string& mode, const std::vector<Photo>& photos,
             std::vector<PhotoResult>* out) {
    const int M = model().num_muscles;
    out->assign(photos.size(), PhotoResult());
    for (size_t i = 0; i < photos.size(); ++i) {
      MYOFACE_RETURN_IF_ERROR(SetNeutral(mode, photos, i));
      const int label = ClassIndex(photos[i].expression);
      PhotoResult& r = (*out)[i];
      myoface::FaceState st;
      if (!SolveOne(photos[i].lm, &st)) continue;
      r.solved = true;
      if (st.top_expression < 0) {
        r.predicted = 0;
      } else {
        for (int c = 1; c < kNumClasses; ++c) {
          if (class_expression_[c] == st.top_expression) r.predicted = c;
        }
      }
      float neutral_weight = 1.0f;
      for (int e = 0; e < st.num_expressions; ++e) neutral_weight -= st.expression_weight[e];
      const int e = class_expression_[label];
      r.label_weight = label == 0 || e < 0 ? neutral_weight : st.expression_weight[e];
      r.top_weight = st.top_expression < 0 ? neutral_weight : st.top_confidence;
      r.normalised.resize(M);
      for (int m = 0; m < M; ++m) r.normalised[m] = Normalised(m, st.contraction[m]);
      r.features.resize(solver_.ExpressionFeatures(nullptr, 0));
      solver_.ExpressionFeatures(r.features.data(), static_cast<int>(r.features.size()));
      if (solver_.calibration().has_neutral) {
        r.calibration = std::make_shared<myoface::PersonCalibration>(solver_.calibration());
      }
    }
    solver_.ClearCalibration();
    return Status::Ok();
  }

  /// The prototype muscles of class c (non-zero, on the side of the range away from rest).
  std::vector<int> PrototypeMuscles(int c) const {
    std::vector<int> out;
    const int e = class_expression_[c];
    if (e < 0) return out;
    const float* v = rig().expression_contractions(e);
    for (int m = 0; m < model().num_muscles; ++m) {
      if (v[m] > rest_[m]) out.push_back(m);
    }
    return out;
  }

  float fire() const { return fire_; }

 private:
  myoface::rigc::LoadedRig loaded_;
  std::vector<uint8_t> arena_bytes_;
  std::unique_ptr<myoface::Arena> arena_;
  myoface::RigSolverBinding binding_;
  myoface::SolverConfig config_;
  myoface::ContractionSolver solver_;
  myoface::ContractionSolver informed_;
  bool informed_on_ = false;
  int class_expression_[kNumClasses] = {};
  std::vector<float> rest_, hi_, lo_;
  float fire_ = 0.1f;
};

ModeResult Aggregate(const std::string& mode, const std::vector<Photo>& photos,
                     const std::vector<PhotoResult>& results) {
  ModeResult r;
  r.mode = mode;
  for (size_t i = 0; i < photos.size(); ++i) {
    if (photos[i].synthetic) continue;
    const int label = ClassIndex(photos[i].expression);
    const PhotoResult& p = results[i];
    ++r.photos;
    r.neutral_photos += label == 0;
    r.confusion[label][p.predicted]++;
    if (!p.solved) {
      ++r.unsolved;
      continue;
    }
    r.correct += p.predicted == label;
    if (label == 0) r.neutral_correct += p.predicted == 0;
    r.true_weight[label].push_back(p.label_weight);
    if (p.predicted == label) r.right_weight[label].push_back(p.top_weight);
    r.normalised[label].push_back(p.normalised);
  }
  return r;
}

struct Firing {
  int muscle;
  float rate, mean;
};

std::vector<Firing> FiringOf(const Evaluator& ev, const ModeResult& r, int c) {
  std::vector<Firing> out;
  for (int m : ev.PrototypeMuscles(c)) {
    int fired = 0;
    double sum = 0.0;
    for (const auto& n : r.normalised[c]) {
      fired += n[m] >= ev.fire();
      sum += n[m];
    }
    const size_t count = r.normalised[c].size();
    out.push_back({m, count ? static_cast<float>(fired) / count : 0.0f,
                   count ? static_cast<float>(sum / count) : 0.0f});
  }
  return out;
}

void PrintMode(const Evaluator& ev, const ModeResult& r) {
  std::printf("== %s: top-1 %d/%d = %.1f %%, neutral photos read neutral %d/%d = %.1f %%%s\n",
              r.mode.c_str(), r.correct, r.photos, 100.0 * r.correct / r.photos, r.neutral_correct,
              r.neutral_photos,
              r.neutral_photos ? 100.0 * r.neutral_correct / r.neutral_photos : 0.0,
              r.unsolved ? " (some photos unsolved)" : "");
  std::printf("%-10s", "label\\read");
  for (int c = 0; c < kNumClasses; ++c) std::printf(" %5.5s", kClasses[c]);
  std::printf(" %5s %8s %8s\n", "other", "w(label)", "w(right)");
  for (int c = 0; c < kNumClasses; ++c) {
    std::printf("%-10s", kClasses[c]);
    for (int p = 0; p <= kNumClasses; ++p) std::printf(" %5d", r.confusion[c][p]);
    std::printf(" %8.2f %8.2f\n", static_cast<double>(Median(r.true_weight[c])),
                static_cast<double>(Median(r.right_weight[c])));
  }
  std::printf(
      "w(label): median weight of the labelled expression; w(right): median weight of the "
      "class read, over the photos read right\n");
  std::printf(
      "prototype muscles: share of the expression's photos with contraction >= %.0f %% "
      "of range, and mean %% of range\n",
      100.0 * ev.fire());
  for (int c = 1; c < kNumClasses; ++c) {
    std::printf("  %-10s", kClasses[c]);
    for (const Firing& f : FiringOf(ev, r, c)) {
      std::printf(" %s %.0f%%/%.0f", ev.rig().muscle(f.muscle).name, 100.0 * f.rate,
                  100.0 * f.mean);
    }
    std::printf("\n");
  }
  std::printf("\n");
}

Json ModeJson(const Evaluator& ev, const ModeResult& r) {
  Json j;
  j["mode"] = r.mode;
  j["photos"] = r.photos;
  j["top1"] = static_cast<double>(r.correct) / r.photos;
  j["neutral_photos"] = r.neutral_photos;
  j["neutral_read_neutral"] =
      r.neutral_photos ? static_cast<double>(r.neutral_correct) / r.neutral_photos : 0.0;
  j["unsolved"] = r.unsolved;
  Json confusion = Json::object();
  Json weight = Json::object();
  Json right_weight = Json::object();
  Json firing = Json::object();
  for (int c = 0; c < kNumClasses; ++c) {
    Json row = Json::object();
    for (int p = 0; p < kNumClasses; ++p) row[kClasses[p]] = r.confusion[c][p];
    row["other"] = r.confusion[c][kNumClasses];
    confusion[kClasses[c]] = row;
    weight[kClasses[c]] = Median(r.true_weight[c]);
    right_weight[kClasses[c]] = Median(r.right_weight[c]);
    if (c == 0) continue;
    Json muscles = Json::object();
    for (const Firing& f : FiringOf(ev, r, c)) {
      muscles[ev.rig().muscle(f.muscle).name] = {{"fires", f.rate}, {"mean", f.mean}};
    }
    firing[kClasses[c]] = muscles;
  }
  j["confusion"] = confusion;
  j["median_label_weight"] = weight;
  j["median_weight_read_right"] = right_weight;
  j["firing"] = firing;
  return j;
}

// ---- Synthetic people: the rig's own faces, for the reading's training only ---------------
//
// A reading fitted on real faces alone learns how these five people differ from the rig
// (every real face, neutral ones included, misfits it the same way) and reads the rig's
// own faces wrongly: its exact neutral as an expression. Synthetic people anchor it: the
// rig's face with a few mm of a person's own shape (brow height, mouth and eye width),
// neutral and each prototype at 35 / 65 / 100 % intensity, frontal at the development
// photos' scale with 0.5 px noise, solved through the same modes. They join every fold's
// training (they hold nothing of a held-out person) and are never counted in a figure.

float Lcg(unsigned* seed) {  // fixed draws for a fixed seed: uniform in [0, 1)
  *seed = *seed * 1664525u + 1013904223u;
  return static_cast<float>(*seed >> 8) / 16777216.0f;
}

void AddSyntheticPeople(const Evaluator& ev, int people, std::vector<Photo>* photos) {
  const myoface::SolverModel& m = ev.model();
  std::vector<float> xyz(3 * m.num_points), c(m.num_muscles);
  unsigned seed = 2026;
  constexpr float kPxPerUnit = 1.3f, kNoisePx = 0.5f;
  const float kIntensity[] = {0.35f, 0.65f, 1.0f};
  for (int p = 0; p < people; ++p) {
    const float brow_up = -2.0f + 5.0f * Lcg(&seed);      // mm
    const float mouth_scale = 0.9f + 0.15f * Lcg(&seed);  // width
    const float eye_scale = 0.95f + 0.1f * Lcg(&seed);
    const std::string subject = "synthetic" + std::to_string(p + 1);
    for (int cl = 0; cl < kNumClasses; ++cl) {
      const int e = cl == 0 ? -1 : ev.rig().FindExpression(kClasses[cl]);
      if (cl > 0 && e < 0) continue;
      for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < m.num_muscles; ++k) {
          c[k] = e < 0 ? 0.0f : kIntensity[i] * ev.rig().expression_contractions(e)[k];
        }
        m.evaluate(m.evaluate_ctx, c.data(), xyz.data(), nullptr);
        Photo ph;
        ph.file = subject + "_" + kClasses[cl] + "_" + std::to_string(i + 1);
        ph.subject = subject;
        ph.expression = kClasses[cl];
        ph.synthetic = true;
        Landmarks& lm = ph.lm;
        lm.count = 68;
        for (int k = 0; k < 68; ++k) {
          lm.x_px[k] = lm.y_px[k] = 0.0f;
          lm.confidence[k] = 0.0f;
        }
        for (int k = 0; k < m.num_points; ++k) {
          const int li = m.landmark_index[k];
          if (li < 0 || li >= 68) continue;
          float x = xyz[3 * k], y = xyz[3 * k + 1];
          if (li >= 17 && li <= 26) y += brow_up;
          if (li >= 48) x *= mouth_scale;
          if (li >= 36 && li <= 47) x *= eye_scale;
          // Uniform noise of standard deviation kNoisePx.
          lm.x_px[li] = 128.0f + kPxPerUnit * x + kNoisePx * 3.4641f * (Lcg(&seed) - 0.5f);
          lm.y_px[li] = 128.0f - kPxPerUnit * y + kNoisePx * 3.4641f * (Lcg(&seed) - 0.5f);
          lm.confidence[li] = 1.0f;
        }
        lm.success = true;
        lm.image_width = lm.image_height = 256;
        photos->push_back(ph);
      }
    }
  }
}

// ---- The fitted expression reading, leave-one-person-out --------------------------------
//
// Each photo's reading features (ContractionSolver::ExpressionFeatures: the inner
// landmarks' displacement from the mode's neutral) do not depend on the reading, so the
// reading is re-fitted here per held-out person on the other people's photos of the same
// mode and applied to the held-out person's photos. The regularisation (logistic: the L2
// penalty; LDA: the shrinkage) is chosen inside the training people (nested
// leave-one-person-out), so nothing of the held-out person is used. The compiled-in tables
// (--write-reading) are the same fit on every person.

/// Which models the nested choice may pick (--reading-model).
enum class ReadingChoice { kAny, kLogistic, kLda };

/// The model choice for `mode`: --reading-model when given, else LDA from the rig's or the
/// automatic neutral and either model (chosen nested, like the regularisation) from the
/// calibrated one. Measured (docs/solver.md, "Real faces"): either model chosen nested
/// reads calibrated photos better than LDA alone (logistic is chosen in every fold), and
/// uncalibrated ones worse (neutral photos read as expressions).
ReadingChoice ReadingChoiceFor(const std::string& reading_model, const std::string& mode) {
  const std::string name = !reading_model.empty() ? reading_model
                           : mode == "calibrated" ? "any"
                                                  : "lda";
  return name == "lda"        ? ReadingChoice::kLda
         : name == "logistic" ? ReadingChoice::kLogistic
                              : ReadingChoice::kAny;
}

const char* ReadingChoiceName(ReadingChoice c) {
  return c == ReadingChoice::kLda ? "lda" : c == ReadingChoice::kLogistic ? "logistic" : "any";
}

/// The candidate fits of `model` (kAny: both models' grids), weakest regularisation first.
std::vector<myoface::ReadingFitOptions> FitGrid(ReadingChoice model) {
  std::vector<myoface::ReadingFitOptions> grid;
  if (model != ReadingChoice::kLogistic) {
    for (float a : {0.1f, 0.2f, 0.35f, 0.5f, 0.7f, 0.9f}) {
      grid.emplace_back();
      grid.back().model = myoface::ReadingModel::kLda;
      grid.back().shrinkage = a;
    }
  }
  if (model != ReadingChoice::kLda) {
    for (float l2 : {0.003f, 0.01f, 0.03f, 0.1f, 0.3f, 1.0f, 3.0f}) {
      grid.emplace_back();
      grid.back().model = myoface::ReadingModel::kLogistic;
      grid.back().l2 = l2;
    }
  }
  return grid;
}

/// What the tables and the generated file print of a fit: "lda 0.5", "logistic 0.01",
/// with a temperature other than 1 "lda 0.5 T 2.31".
std::string FitName(const myoface::ReadingFitOptions& o, float temperature = 1.0f) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s %g", myoface::ReadingModelName(o.model),
                static_cast<double>(o.model == myoface::ReadingModel::kLda ? o.shrinkage : o.l2));
  std::string out = buf;
  if (temperature != 1.0f) {
    std::snprintf(buf, sizeof buf, " T %.3g", static_cast<double>(temperature));
    out += buf;
  }
  return out;
}

myoface::ReadingNeutral ReadingNeutralOf(const std::string& mode) {
  return mode == "single"      ? myoface::ReadingNeutral::kModel
         : mode == "automatic" ? myoface::ReadingNeutral::kAutomatic
                               : myoface::ReadingNeutral::kCalibrated;
}

/// Fits on the solved photos `train` (indices into photos/results).
Status FitOn(const std::vector<Photo>& photos, const std::vector<PhotoResult>& results,
             const std::vector<size_t>& train, const myoface::ReadingFitOptions& fit,
             myoface::ExpressionReadingTable* t) {
  std::vector<float> x;
  std::vector<int> y;
  for (size_t i : train) {
    if (!results[i].solved || results[i].features.size() != myoface::kReadingFeatures) continue;
    x.insert(x.end(), results[i].features.begin(), results[i].features.end());
    y.push_back(ClassIndex(photos[i].expression));
  }
  return myoface::FitExpressionReading(x.data(), y.data(), static_cast<int>(y.size()), fit, t);
}

/// The class read from `features`, the weight of class `label` and of the class read.
int Read(const myoface::ExpressionReadingTable& t, const std::vector<float>& features, int label,
         float* label_weight, float* top_weight = nullptr) {
  float w[myoface::kReadingClasses];
  myoface::ReadExpression(t, features.data(), w);
  int best = 0;
  for (int c = 1; c < myoface::kReadingClasses; ++c) {
    if (w[c] > w[best]) best = c;
  }
  *label_weight = w[label];
  if (top_weight) *top_weight = w[best];
  return best;
}

/// Leave-one-person-out within `people`: for each person, the reading fitted on the other
/// people of it (and the synthetic people), handed with each of the held person's solved
/// photos to `read(table, photo index)`.
template <typename ReadFn>
Status ForEachLopoRead(const std::vector<Photo>& photos, const std::vector<PhotoResult>& results,
                       const std::set<std::string>& people, const myoface::ReadingFitOptions& fit,
                       ReadFn&& read) {
  for (const std::string& held : people) {
    std::vector<size_t> train;
    for (size_t i = 0; i < photos.size(); ++i) {
      if (photos[i].synthetic || (photos[i].subject != held && people.count(photos[i].subject))) {
        train.push_back(i);
      }
    }
    myoface::ExpressionReadingTable t;
    MYOFACE_RETURN_IF_ERROR(FitOn(photos, results, train, fit, &t));
    for (size_t i = 0; i < photos.size(); ++i) {
      if (photos[i].subject != held || !results[i].solved) continue;
      read(t, i);
    }
  }
  return Status::Ok();
}

/// Each solved photo of `people` scored by a fit on the others of `people` (and the
/// synthetic people): scores[i * 7 + c] for photo i (other photos' rows left 0), and
/// whether each photo was scored.
Status LopoScores(const std::vector<Photo>& photos, const std::vector<PhotoResult>& results,
                  const std::set<std::string>& people, const myoface::ReadingFitOptions& fit,
                  std::vector<float>* scores, std::vector<bool>* scored) {
  scores->assign(photos.size() * myoface::kReadingClasses, 0.0f);
  scored->assign(photos.size(), false);
  return ForEachLopoRead(photos, results, people, fit,
                         [&](const myoface::ExpressionReadingTable& t, size_t i) {
                           myoface::ScoreExpression(t, results[i].features.data(),
                                                    scores->data() + i * myoface::kReadingClasses);
                           (*scored)[i] = true;
                         });
}

/// The temperature of `fit` (FitReadingTemperature, with the floors) on the photos of
/// `people`, each scored leave-one-person-out within `people`.
struct TemperatureFloors {
  float neutral = 0.0f, expression = 0.0f;
};
Status LopoTemperature(const std::vector<Photo>& photos, const std::vector<PhotoResult>& results,
                       const std::set<std::string>& people, const myoface::ReadingFitOptions& fit,
                       const TemperatureFloors& floors, float* temperature) {
  std::vector<float> all;
  std::vector<bool> scored;
  MYOFACE_RETURN_IF_ERROR(LopoScores(photos, results, people, fit, &all, &scored));
  std::vector<float> s;
  std::vector<int> y;
  for (size_t i = 0; i < photos.size(); ++i) {
    if (!scored[i]) continue;
    s.insert(s.end(), all.begin() + i * myoface::kReadingClasses,
             all.begin() + (i + 1) * myoface::kReadingClasses);
    y.push_back(ClassIndex(photos[i].expression));
  }
  return myoface::FitReadingTemperature(s.data(), y.data(), static_cast<int>(y.size()), temperature,
                                        floors.neutral, floors.expression);
}

/// How well `fit` reads the photos of `people`, each read by a fit on the others of it (and
/// the synthetic people): the photos read right, and the mean cross-entropy of their labels
/// at the temperature that minimises it (FitReadingTemperature without floors).
struct LopoMerit {
  int correct = 0;
  double cross_entropy = 0.0;
  /// More right readings; ties: the lower cross-entropy.
  bool BetterThan(const LopoMerit& o) const {
    return correct != o.correct ? correct > o.correct : cross_entropy < o.cross_entropy;
  }
};
Status LopoScore(const std::vector<Photo>& photos, const std::vector<PhotoResult>& results,
                 const std::set<std::string>& people, const myoface::ReadingFitOptions& fit,
                 LopoMerit* merit) {
  std::vector<float> all;
  std::vector<bool> scored;
  MYOFACE_RETURN_IF_ERROR(LopoScores(photos, results, people, fit, &all, &scored));
  std::vector<float> s;
  std::vector<int> y;
  for (size_t i = 0; i < photos.size(); ++i) {
    if (!scored[i]) continue;
    s.insert(s.end(), all.begin() + i * myoface::kReadingClasses,
             all.begin() + (i + 1) * myoface::kReadingClasses);
    y.push_back(ClassIndex(photos[i].expression));
  }
  const int n = static_cast<int>(y.size());
  float T = 1.0f;
  MYOFACE_RETURN_IF_ERROR(myoface::FitReadingTemperature(s.data(), y.data(), n, &T));
  *merit = LopoMerit();
  for (int i = 0; i < n; ++i) {
    float w[myoface::kReadingClasses], scaled[myoface::kReadingClasses];
    int best = 0;
    for (int c = 0; c < myoface::kReadingClasses; ++c) {
      scaled[c] = s[static_cast<size_t>(i) * myoface::kReadingClasses + c] / T;
      if (scaled[c] > scaled[best]) best = c;
    }
    myoface::ExpressionWeights(scaled, w);
    merit->correct += best == y[i];
    merit->cross_entropy -= std::log(std::max(w[y[i]], 1e-30f));
  }
  if (n > 0) merit->cross_entropy /= n;
  return Status::Ok();
}

/// The grid's model and regularisation with the most right readings, leave-one-person-out
/// within `people`; ties (common: a few dozen photos) go to the lower held-out
/// cross-entropy, which uses how surely each photo is read, not only whether it is read
/// right.
Status ChooseFit(const std::vector<Photo>& photos, const std::vector<PhotoResult>& results,
                 const std::set<std::string>& people, ReadingChoice model,
                 myoface::ReadingFitOptions* fit) {
  bool first = true;
  LopoMerit best;
  for (const myoface::ReadingFitOptions& candidate : FitGrid(model)) {
    LopoMerit merit;
    MYOFACE_RETURN_IF_ERROR(LopoScore(photos, results, people, candidate, &merit));
    if (first || merit.BetterThan(best)) {
      first = false;
      best = merit;
      *fit = candidate;
    }
  }
  return Status::Ok();
}

/// Replaces each solved photo's reading by the LOPO reading (nested choice of the
/// regularisation); `chosen[person]` gets the value used for that person, and
/// `held_table` (when set) each held-out person with the table read for them.
Status ReadLeaveOnePersonOut(
    const std::vector<Photo>& photos, ReadingChoice model, const TemperatureFloors* temperature,
    std::vector<PhotoResult>* results, std::map<std::string, std::string>* chosen,
    const std::function<Status(const std::string&, const myoface::ExpressionReadingTable&)>&
        held_table) {
  std::set<std::string> people;
  for (const Photo& p : photos) {
    if (!p.synthetic) people.insert(p.subject);
  }
  if (people.size() < 3) {
    return Status::Error(myoface::StatusCode::kInvalidArgument,
                         "the fitted reading needs photos of at least 3 people for "
                         "leave-one-person-out (use --reading prototypes)");
  }
  for (const std::string& held : people) {
    std::set<std::string> others = people;
    others.erase(held);
    myoface::ReadingFitOptions fit;
    MYOFACE_RETURN_IF_ERROR(ChooseFit(photos, *results, others, model, &fit));
    // The temperature, like the regularisation, from the other people only.
    float T = 1.0f;
    if (temperature) {
      MYOFACE_RETURN_IF_ERROR(LopoTemperature(photos, *results, others, fit, *temperature, &T));
    }
    (*chosen)[held] = FitName(fit, T);
    std::vector<size_t> train;
    for (size_t i = 0; i < photos.size(); ++i) {
      if (photos[i].subject != held) train.push_back(i);
    }
    myoface::ExpressionReadingTable t;
    MYOFACE_RETURN_IF_ERROR(FitOn(photos, *results, train, fit, &t));
    myoface::ScaleExpressionReading(T, &t);
    for (size_t i = 0; i < photos.size(); ++i) {
      PhotoResult& r = (*results)[i];
      if (photos[i].subject != held || !r.solved) continue;
      r.predicted =
          Read(t, r.features, ClassIndex(photos[i].expression), &r.label_weight, &r.top_weight);
    }
    if (held_table) MYOFACE_RETURN_IF_ERROR(held_table(held, t));
  }
  return Status::Ok();
}

void PrintFloats(std::FILE* f, const float* v, int n) {
  for (int i = 0; i < n; ++i) {
    std::fprintf(f, "%s%.6g", i == 0 ? "" : (i % 8 == 0 ? ",\n     " : ", "),
                 static_cast<double>(v[i]));
  }
}

/// Writes the compiled-in reading (solver/src/default_expression_reading.cpp): per mode
/// the fit on every person at the regularisation chosen leave-one-person-out over them.
Status WriteReading(const Options& o, const Evaluator& ev, const std::vector<std::string>& modes,
                    const std::vector<Photo>& photos,
                    const std::vector<std::vector<PhotoResult>>& results) {
  auto set = std::make_unique<myoface::ExpressionReadingSet>();
  int class_expression[myoface::kReadingClasses];
  for (int c = 0; c < myoface::kReadingClasses; ++c) {
    class_expression[c] = c == 0 ? -1 : ev.rig().FindExpression(myoface::kReadingClassNames[c]);
  }
  MYOFACE_RETURN_IF_ERROR(
      myoface::MakeExpressionReadingKey(ev.model(), class_expression, &set->key));
  std::set<std::string> people;
  for (const Photo& p : photos) {
    if (!p.synthetic) people.insert(p.subject);
  }
  std::vector<size_t> all(photos.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  std::string fit_name[myoface::kReadingNeutrals];
  bool have[myoface::kReadingNeutrals] = {};
  for (size_t k = 0; k < modes.size(); ++k) {
    const int n = static_cast<int>(ReadingNeutralOf(modes[k]));
    myoface::ReadingFitOptions fit;
    MYOFACE_RETURN_IF_ERROR(
        ChooseFit(photos, results[k], people, ReadingChoiceFor(o.reading_model, modes[k]), &fit));
    float T = 1.0f;
    if (!o.no_temperature) {
      MYOFACE_RETURN_IF_ERROR(LopoTemperature(photos, results[k], people, fit,
                                              {o.neutral_floor, o.expression_floor}, &T));
    }
    fit_name[n] = FitName(fit, T);
    MYOFACE_RETURN_IF_ERROR(FitOn(photos, results[k], all, fit, &set->table[n]));
    myoface::ScaleExpressionReading(T, &set->table[n]);
    have[n] = true;
  }
  for (int n = 0; n < myoface::kReadingNeutrals; ++n) {
    if (!have[n]) {
      return Status::Error(myoface::StatusCode::kInvalidArgument,
                           "--write-reading needs all three modes (single, automatic, calibrated)");
    }
  }
  std::FILE* f = std::fopen(o.write_reading.c_str(), "w");
  if (!f) {
    return Status::Error(myoface::StatusCode::kIoError, "cannot write %s", o.write_reading.c_str());
  }
  std::fprintf(f,
               "// The default rig's expression reading (expression_reading.h). Written by\n"
               "//   myoface eval-real DIR --write-reading FILE\n"
               "// on %zu photos (%zu real people: the development set of docs/solver.md, \"Real "
               "faces\";\n// the rest synthetic people, cmd_eval_real.cpp):\n"
               "// per kind of neutral, fitted on every person with the model, regularisation and\n"
               "// temperature chosen leave-one-person-out\n"
               "//   rig's neutral: %s\n//   automatic:     %s\n//   calibrated:    %s\n"
               "// Do not edit; re-run the command after changing the rig or the features.\n"
               "#include \"myoface/solver/expression_reading.h\"\n\n"
               "namespace myoface {\nnamespace {\n\n"
               "// clang-format off\n"
               "constexpr ExpressionReadingSet kSet = {\n"
               "  // key: muscles, reading points' neutral x, y, class prototypes\n"
               "  {%d,\n    {",
               photos.size(), people.size(), fit_name[0].c_str(), fit_name[1].c_str(),
               fit_name[2].c_str(), set->key.num_muscles);
  PrintFloats(f, set->key.neutral_xy, myoface::kReadingFeatures);
  std::fprintf(f, "},\n    {");
  for (int c = 0; c < myoface::kReadingClasses; ++c) {
    std::fprintf(f, "%s{", c == 0 ? "" : ",\n     ");
    PrintFloats(f, set->key.prototype[c], set->key.num_muscles);
    std::fprintf(f, "}");
  }
  std::fprintf(f, "}},\n  {\n");
  const char* const kNeutralNames[] = {"the rig's neutral", "automatic neutral",
                                       "calibrated neutral"};
  for (int n = 0; n < myoface::kReadingNeutrals; ++n) {
    std::fprintf(f, "    // %s\n    {{", kNeutralNames[n]);
    for (int c = 0; c < myoface::kReadingClasses; ++c) {
      std::fprintf(f, "%s{", c == 0 ? "" : ",\n      ");
      PrintFloats(f, set->table[n].weight[c], myoface::kReadingFeatures);
      std::fprintf(f, "}");
    }
    std::fprintf(f, "},\n     {");
    PrintFloats(f, set->table[n].bias, myoface::kReadingClasses);
    std::fprintf(f, "}}%s\n", n + 1 < myoface::kReadingNeutrals ? "," : "");
  }
  std::fprintf(f,
               "  }};\n// clang-format on\n\n}  // namespace\n\n"
               "const ExpressionReadingSet& DefaultExpressionReading() { return kSet; }\n\n"
               "}  // namespace myoface\n");
  const bool ok = std::fclose(f) == 0;
  return ok ? Status::Ok()
            : Status::Error(myoface::StatusCode::kIoError, "cannot write %s",
                            o.write_reading.c_str());
}

int Execute(const Options& o) {
  using namespace myoface::cli;
  std::vector<std::string> modes;
  {
    std::stringstream ss(o.modes);
    std::string m;
    while (std::getline(ss, m, ',')) {
      if (m != "single" && m != "automatic" && m != "calibrated") {
        std::fprintf(stderr,
                     "myoface eval-real: --modes takes single, automatic, calibrated; got \"%s\"\n",
                     m.c_str());
        return kExitUsage;
      }
      modes.push_back(m);
    }
  }
  if (o.fit_intensity && o.reading != "prototypes") {
    std::fprintf(stderr,
                 "myoface eval-real: --fit-intensity fits the prototype fit's intensity; add "
                 "--reading prototypes\n");
    return kExitUsage;
  }
  std::vector<Photo> photos;
  Status st = ReadPhotos(o, &photos);
  if (!st.ok()) {
    std::fprintf(stderr, "myoface eval-real: %s\n", st.message());
    return kExitError;
  }
  Evaluator ev;
  if (!(st = ev.Init(o)).ok()) {
    std::fprintf(stderr, "myoface eval-real: %s\n", st.message());
    return kExitError;
  }
  std::set<std::string> subjects;
  for (const Photo& p : photos) subjects.insert(p.subject);
  const size_t real_photos = photos.size();
  if (o.reading == "fitted") AddSyntheticPeople(ev, o.synthetic, &photos);
  Json out;
  out["photos"] = real_photos;
  out["synthetic_photos"] = photos.size() - real_photos;
  out["subjects"] = subjects.size();
  out["fire_threshold"] = o.fire;
  out["modes"] = Json::array();
  if (!o.json) {
    std::printf(
        "%zu photos of %zu people, rig \"%s\"; each photo solved on its own, its neutral "
        "from the same person's other photos (leave-one-photo-out)\n\n",
        real_photos, subjects.size(), ev.rig().name());
  }
  // Per mode, the photos' readings: at the configured intensity, or with --fit-intensity
  // at the intensity fitted on the other people (leave-one-person-out).
  std::vector<std::vector<PhotoResult>> chosen(modes.size());
  if (!o.fit_intensity) {
    for (size_t k = 0; k < modes.size(); ++k) {
      if (!(st = ev.Run(modes[k], photos, &chosen[k])).ok()) {
        std::fprintf(stderr, "myoface eval-real: %s\n", st.message());
        return kExitError;
      }
    }
  } else {
    std::vector<float> grid;
    for (int g = 2; g <= 10; ++g) grid.push_back(0.1f * g);
    // results[g][mode][photo]
    std::vector<std::vector<std::vector<PhotoResult>>> results(grid.size());
    for (size_t g = 0; g < grid.size(); ++g) {
      results[g].resize(modes.size());
      if (!(st = ev.SetIntensity(grid[g])).ok()) {
        std::fprintf(stderr, "myoface eval-real: %s\n", st.message());
        return kExitError;
      }
      for (size_t k = 0; k < modes.size(); ++k) {
        if (!(st = ev.Run(modes[k], photos, &results[g][k])).ok()) {
          std::fprintf(stderr, "myoface eval-real: %s\n", st.message());
          return kExitError;
        }
      }
    }
    // The intensity with the most right readings over every mode on `train` photos
    // (ties: the larger, closer to the rig's prototypes).
    auto best = [&](const std::string& held_out) {
      size_t bg = 0;
      int bc = -1;
      for (size_t g = 0; g < grid.size(); ++g) {
        int correct = 0;
        for (size_t k = 0; k < modes.size(); ++k) {
          for (size_t i = 0; i < photos.size(); ++i) {
            if (photos[i].subject == held_out || photos[i].synthetic) continue;
            correct += results[g][k][i].predicted == ClassIndex(photos[i].expression);
          }
        }
        if (correct >= bc) {
          bc = correct;
          bg = g;
        }
      }
      return bg;
    };
    Json fitted = Json::object();
    for (size_t k = 0; k < modes.size(); ++k) chosen[k].assign(photos.size(), PhotoResult());
    for (const std::string& subject : subjects) {
      const size_t g = best(subject);
      fitted[subject] = grid[g];
      for (size_t k = 0; k < modes.size(); ++k) {
        for (size_t i = 0; i < photos.size(); ++i) {
          if (photos[i].subject == subject) chosen[k][i] = results[g][k][i];
        }
      }
    }
    const float all = grid[best("")];
    out["intensity_fitted_without"] = fitted;
    out["intensity_fitted_on_all"] = all;
    if (!o.json) {
      std::printf("expression intensity fitted leave-one-person-out (grid 0.2..1.0):");
      for (auto& [subject, value] : fitted.items()) {
        std::printf(" without %s %.1f", subject.c_str(), value.get<double>());
      }
      std::printf("; on all people %.1f\n\n", static_cast<double>(all));
    }
  }
  if (!o.write_reading.empty()) {
    if (!(st = WriteReading(o, ev, modes, photos, chosen)).ok()) {
      std::fprintf(stderr, "myoface eval-real: %s\n", st.message());
      return kExitError;
    }
  }
  if (o.reading == "fitted") {
    Json fits = Json::object();
    Json models = Json::object();
    for (size_t k = 0; k < modes.size(); ++k) {
      const ReadingChoice reading_model = ReadingChoiceFor(o.reading_model, modes[k]);
      models[modes[k]] = ReadingChoiceName(reading_model);
      std::map<std::string, std::string> used;
      const TemperatureFloors floors{o.neutral_floor, o.expression_floor};
      auto resolve = [&](const std::string& held, const myoface::ExpressionReadingTable& t) {
        return ev.Resolve(modes[k], photos, held, t, &chosen[k]);
      };
      if (!(st = ReadLeaveOnePersonOut(
                photos, reading_model, o.no_temperature ? nullptr : &floors, &chosen[k], &used,
                ev.informed_on()
                    ? std::function<Status(const std::string&,
                                           const myoface::ExpressionReadingTable&)>(resolve)
                    : nullptr))
               .ok()) {
        std::fprintf(stderr, "myoface eval-real: %s\n", st.message());
        return kExitError;
      }
      Json m = Json::object();
      for (const auto& [person, a] : used) m[person] = a;
      fits[modes[k]] = m;
      if (!o.json) {
        std::printf(
            "%s: reading fitted leave-one-person-out (%s), model and temperature chosen on the "
            "others:",
            modes[k].c_str(), ReadingChoiceName(reading_model));
        for (const auto& [person, fit] : used) {
          std::printf(" without %s %s", person.c_str(), fit.c_str());
        }
        std::printf("\n");
      }
    }
    out["reading"] = "fitted, leave-one-person-out";
    out["reading_model"] = models;
    out["reading_fit_without"] = fits;
    if (!o.json) std::printf("\n");
  } else {
    out["reading"] = "prototypes";
  }
  if (!o.features.empty()) {
    std::FILE* f = std::fopen(o.features.c_str(), "w");
    if (!f) {
      std::fprintf(stderr, "myoface eval-real: cannot write %s\n", o.features.c_str());
      return kExitError;
    }
    std::fprintf(f, "mode,file,subject,expression,features...\n");
    for (size_t k = 0; k < modes.size(); ++k) {
      for (size_t i = 0; i < photos.size(); ++i) {
        const PhotoResult& p = chosen[k][i];
        if (!p.solved) continue;
        std::fprintf(f, "%s,%s,%s,%s", modes[k].c_str(), photos[i].file.c_str(),
                     photos[i].subject.c_str(), photos[i].expression.c_str());
        for (float v : p.features) std::fprintf(f, ",%.5f", static_cast<double>(v));
        std::fprintf(f, "\n");
      }
    }
    std::fclose(f);
  }
  for (size_t k = 0; k < modes.size(); ++k) {
    const ModeResult r = Aggregate(modes[k], photos, chosen[k]);
    if (o.json) {
      out["modes"].push_back(ModeJson(ev, r));
    } else {
      PrintMode(ev, r);
    }
  }
  if (o.json) std::printf("%s\n", out.dump(2).c_str());
  return kExitOk;
}

void Setup(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "eval-real", "Accuracy on labelled photos of real faces (landmark CSVs or images)");
  cmd->add_option("dir", o->dir, "Directory with the photos / landmark files and labels.csv")
      ->required();
  cmd->add_option("--labels", o->labels,
                  "Labels file (file,subject,expression); default DIR/labels.csv");
  myoface::cli::AddRigOption(cmd, &o->rig);
  cmd->add_option("--modes", o->modes, "Comma-separated: single, automatic, calibrated")
      ->capture_default_str();
  cmd->add_option("--fire", o->fire, "A muscle fires at this fraction of its range")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--dlib-model", o->dlib_model, "dlib 68-point shape predictor (for images)")
      ->capture_default_str();
  o->solver.AddOptions(cmd);
  cmd->add_option("--intensity", o->intensity,
                  "Override the expression intensity (SolverConfig::expression_intensity)")
      ->check(CLI::Range(0.01, 1.0));
  cmd->add_flag("--fit-intensity", o->fit_intensity,
                "Fit the expression intensity leave-one-person-out and report each person at "
                "the value fitted on the others");
  cmd->add_flag("--no-identity", o->no_identity,
                "Solve without the identity modes (SolverConfig::identity = false)");
  cmd->add_flag("--no-temperature", o->no_temperature,
                "Fitted reading: keep the fit's own weights (temperature 1) instead of the "
                "temperature fitted leave-one-person-out on the training people");
  cmd->add_option("--neutral-floor", o->neutral_floor,
                  "Temperature: the median neutral weight of the training people's neutral "
                  "photos stays at least this")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--expression-floor", o->expression_floor,
                  "Temperature: the median weight of the training people's expressive photos "
                  "read right stays at least this")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_flag("--json", o->json, "Print JSON instead of tables");
  cmd->add_option("--reading", o->reading,
                  "Expression weights: fitted (the reading re-fitted leave-one-person-out "
                  "on these photos) or prototypes (the rig's prototype fit)")
      ->check(CLI::IsMember({"fitted", "prototypes"}))
      ->capture_default_str();
  cmd->add_option("--synthetic", o->synthetic,
                  "Synthetic people (the rig's own faces) added to the fitted reading's "
                  "training")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  cmd->add_option("--reading-model", o->reading_model,
                  "The fitted reading's model in every mode: logistic (regression), lda "
                  "(shrinkage) or any (the better of them, chosen leave-one-person-out like the "
                  "regularisation); default lda from the rig's and the automatic neutral, any "
                  "from the calibrated one")
      ->check(CLI::IsMember({"any", "logistic", "lda"}));
  cmd->add_option("--write-reading", o->write_reading,
                  "Write the reading fitted on every photo as the compiled-in tables "
                  "(solver/src/default_expression_reading.cpp)");
  cmd->add_option("--features", o->features,
                  "Write each photo's signed normalised contractions per mode to this CSV");
  cmd->callback([o, exit_code] { *exit_code = Execute(*o); });
}

}  // namespace

MYOFACE_COMMAND("eval-real", Setup);
