// DlibLandmarkDetector: the only file that includes dlib. See dlib_landmark_detector.h.
#include "myoface/platform/input/dlib_landmark_detector.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <vector>

#include <dlib/image_processing.h>
#include <dlib/serialize.h>

#include "dlib_gray_view_image.h"
#include "face_search_worker.h"
#include "myoface/core/ibug68.h"
#include "myoface/platform/input/shape_model.h"

namespace myoface::platform {
namespace {

constexpr int kPoints = kIbugPoints;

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

// The 68-point model's cascade, run without allocating. dlib's shape_predictor::operator()
// allocates on every call (about 335 blocks for this model: a std::vector of features, the
// point vectors of find_similarity_transform in each of the 15 cascade levels, and the
// result). The model file holds exactly the data below (dlib's serialisation, version 1),
// so we read it into buffers sized once and evaluate dlib's own regression trees on it.
// The arithmetic follows dlib/image_processing/shape_predictor.h step by step; the only
// difference is that the final points are returned with sub-pixel precision instead of
// being rounded to integers (the solver benefits from the extra precision).
class CascadePredictor {
 public:
  Status Load(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
      return Status::Error(StatusCode::kNotFound, "dlib shape predictor %s: cannot open",
                           path.c_str());
    try {
      int version = 0;
      dlib::deserialize(version, in);
      if (version != 1) {
        return Status::Error(StatusCode::kCorrupt,
                             "dlib shape predictor %s: version %d, expected 1", path.c_str(),
                             version);
      }
      dlib::deserialize(initial_shape_, in);
      dlib::deserialize(forests_, in);
      dlib::deserialize(anchor_idx_, in);
      dlib::deserialize(deltas_, in);
    } catch (const std::exception& e) {
      return Status::Error(StatusCode::kCorrupt, "dlib shape predictor %s cannot be loaded: %s",
                           path.c_str(), e.what());
    }
    if (initial_shape_.size() != 2 * kPoints || forests_.size() != anchor_idx_.size() ||
        forests_.size() != deltas_.size()) {
      return Status::Error(StatusCode::kCorrupt,
                           "dlib shape predictor %s has %ld coordinates and %zu/%zu/%zu cascade "
                           "levels; the iBUG-68 model is needed",
                           path.c_str(), static_cast<long>(initial_shape_.size()), forests_.size(),
                           anchor_idx_.size(), deltas_.size());
    }
    size_t features = 0;
    for (size_t i = 0; i < deltas_.size(); ++i) {
      if (anchor_idx_[i].size() != deltas_[i].size()) {
        return Status::Error(StatusCode::kCorrupt,
                             "dlib shape predictor %s: level %zu is inconsistent", path.c_str(), i);
      }
      for (unsigned long a : anchor_idx_[i]) {
        if (a >= static_cast<unsigned long>(kPoints)) {
          return Status::Error(StatusCode::kCorrupt,
                               "dlib shape predictor %s: anchor %lu out of range", path.c_str(), a);
        }
      }
      for (const auto& tree : forests_[i]) {
        for (const auto& split : tree.splits) {
          if (split.idx1 >= deltas_[i].size() || split.idx2 >= deltas_[i].size()) {
            return Status::Error(StatusCode::kCorrupt,
                                 "dlib shape predictor %s: split index out of range", path.c_str());
          }
        }
        for (const auto& leaf : tree.leaf_values) {
          if (leaf.size() != 2 * kPoints) {
            return Status::Error(StatusCode::kCorrupt, "dlib shape predictor %s: leaf of size %ld",
                                 path.c_str(), static_cast<long>(leaf.size()));
          }
        }
      }
      features = std::max(features, deltas_[i].size());
    }
    features_.assign(features, 0.0f);  // the one buffer every call reuses
    return Status::Ok();
  }

  // Predicts the shape in the box (left, top, right, bottom: dlib's inclusive rectangle).
  void Predict(const GrayView& img, long left, long top, long right, long bottom, float* x,
               float* y) {
    float shape[2 * kPoints];
    for (int i = 0; i < 2 * kPoints; ++i) shape[i] = initial_shape_(i);
    // unnormalizing_tform(rect): (0,0) -> top-left, (1,1) -> bottom-right.
    const float sx = static_cast<float>(right - left), sy = static_cast<float>(bottom - top);
    const float ox = static_cast<float>(left), oy = static_cast<float>(top);
    for (size_t level = 0; level < forests_.size(); ++level) {
      // find_tform_between_shapes(initial, current): the least-squares similarity (2x2 part).
      float m00, m01, m10, m11;
      Similarity(shape, &m00, &m01, &m10, &m11);
      const auto& anchors = anchor_idx_[level];
      const auto& deltas = deltas_[level];
      for (size_t i = 0; i < deltas.size(); ++i) {
        const float dx = deltas[i].x(), dy = deltas[i].y();
        const unsigned long a = anchors[i];
        const float u = m00 * dx + m01 * dy + shape[2 * a];
        const float v = m10 * dx + m11 * dy + shape[2 * a + 1];
        const long px = static_cast<long>(std::floor(ox + sx * u + 0.5f));
        const long py = static_cast<long>(std::floor(oy + sy * v + 0.5f));
        features_[i] = (px >= 0 && py >= 0 && px < img.width && py < img.height)
                           ? static_cast<float>(img.data[py * img.stride_bytes + px])
                           : 0.0f;
      }
      unsigned long leaf = 0;
      for (const auto& tree : forests_[level]) {
        const dlib::matrix<float, 0, 1>& delta = tree(features_, leaf);
        const float* d = &delta(0);
        for (int k = 0; k < 2 * kPoints; ++k) shape[k] += d[k];
      }
    }
    for (int i = 0; i < kPoints; ++i) {
      x[i] = ox + sx * shape[2 * i];
      y[i] = oy + sy * shape[2 * i + 1];
    }
  }

  /// Pixel intensities sampled by the last cascade level of the last Predict(), at points
  /// anchored to the landmarks: an appearance signature of the face, used by the fit check.
  const std::vector<float>& last_features() const { return features_; }
  size_t last_feature_count() const { return deltas_.empty() ? 0 : deltas_.back().size(); }

 private:
  // Scaled rotation [m00 m01; m10 m11] taking the centred initial shape onto the centred
  // current shape in the least-squares sense (Umeyama without reflection, in 2-D closed form).
  void Similarity(const float* cur, float* m00, float* m01, float* m10, float* m11) const {
    double icx = 0, icy = 0, ccx = 0, ccy = 0;
    for (int i = 0; i < kPoints; ++i) {
      icx += initial_shape_(2 * i);
      icy += initial_shape_(2 * i + 1);
      ccx += cur[2 * i];
      ccy += cur[2 * i + 1];
    }
    icx /= kPoints;
    icy /= kPoints;
    ccx /= kPoints;
    ccy /= kPoints;
    double dot = 0, cross = 0, norm = 0;
    for (int i = 0; i < kPoints; ++i) {
      const double px = initial_shape_(2 * i) - icx, py = initial_shape_(2 * i + 1) - icy;
      const double qx = cur[2 * i] - ccx, qy = cur[2 * i + 1] - ccy;
      dot += px * qx + py * qy;
      cross += px * qy - py * qx;
      norm += px * px + py * py;
    }
    const double a = norm > 0 ? dot / norm : 1.0, b = norm > 0 ? cross / norm : 0.0;
    *m00 = static_cast<float>(a);
    *m01 = static_cast<float>(-b);
    *m10 = static_cast<float>(b);
    *m11 = static_cast<float>(a);
  }

  dlib::matrix<float, 0, 1> initial_shape_;
  std::vector<std::vector<dlib::impl::regression_tree>> forests_;
  std::vector<std::vector<unsigned long>> anchor_idx_;
  std::vector<std::vector<dlib::vector<float, 2>>> deltas_;
  std::vector<float> features_;
};

// Normalises v[0..n) to zero mean and unit norm into out; returns false for a flat patch.
bool Normalise(const float* v, size_t n, float* out) {
  double mean = 0;
  for (size_t i = 0; i < n; ++i) mean += v[i];
  mean /= static_cast<double>(n);
  double sq = 0;
  for (size_t i = 0; i < n; ++i) sq += (v[i] - mean) * (v[i] - mean);
  if (sq < 1e-6 * static_cast<double>(n)) return false;
  const double inv = 1.0 / std::sqrt(sq);
  for (size_t i = 0; i < n; ++i) out[i] = static_cast<float>((v[i] - mean) * inv);
  return true;
}

// Intersection over union of two boxes (0 when either is empty).
float Iou(const FaceBox& a, const FaceBox& b) {
  const float ix = std::min(a.left + a.width, b.left + b.width) - std::max(a.left, b.left);
  const float iy = std::min(a.top + a.height, b.top + b.height) - std::max(a.top, b.top);
  if (ix <= 0 || iy <= 0) return 0.0f;
  const float inter = ix * iy;
  const float uni = a.width * a.height + b.width * b.height - inter;
  return uni > 0 ? inter / uni : 0.0f;
}

}  // namespace

struct DlibLandmarkDetector::Impl {
  DlibDetectorOptions options;
  DlibFaceDetector face;               // HOG detection
  DetectionAhead* ahead = nullptr;     // detections computed ahead, or none
  DetectionAhead* attached = nullptr;  // the pipelined run's stage (ahead while it runs)
  CascadePredictor predictor;          // allocation-free, from a dlib .dat
  // The compact model (.myl) instead, when options.model_path is one: file and scratch in
  // one arena sized at Init().
  bool compact = false;
  std::unique_ptr<unsigned char[]> compact_buffer;
  std::unique_ptr<Arena> compact_arena;
  ShapePredictor compact_predictor;
  double model_load_s = 0;               // the landmark model's read and check at the last Init()
  dlib::shape_predictor dlib_predictor;  // dlib's own, when options.use_dlib_shape_predictor
  bool ready = false;
  DlibDetectorStats stats;

  // Tracking state.
  bool tracking = false;
  int frames_since_detection = 0;
  float prev_x[kPoints] = {}, prev_y[kPoints] = {};
  float ref_x[kPoints] = {}, ref_y[kPoints] = {};  // shape at the last detection
  float prev_scale = 0;
  // Appearance at the last detection: normalised last-level features (sized at Init()).
  std::vector<float> ref_features, cur_features;
  bool have_ref_features = false;
  float last_correlation = 0;
  float last_score = 0;
  // Detector box relative to the landmarks' ShapeFrame at the last detection.
  float box_dx = 0, box_dy = 0, box_w = 0, box_h = 0;

  // background_detection: the search thread and what the track was when it was asked.
  FaceSearchWorker worker;
  uint32_t ticket = 0;            // of the search in flight; Reset() and restarts move it on
  uint32_t track_id = 0;          // counts track (re)starts
  bool search_for_track = false;  // the search in flight was asked by track `search_track`
  uint32_t search_track = 0;
  float search_x[kPoints] = {}, search_y[kPoints] = {};  // landmarks of the searched frame
  FaceBox search_box;  // the track's box on the searched frame (what its detection must match)
  std::vector<float> search_features;  // their normalised appearance (sized at Init())
  bool search_have_features = false;
  int frames_since_search = 0;
  bool have_last_box = false;  // where the face was last (neighbourhood of the next search)
  FaceBox last_box;
  float last_error = 0;  // this frame's aligned shape error

  // The model must be loaded; the frame checks are the face detector's (it was sized for
  // the same frames at Init()).
  Status CheckFrame(const GrayView& frame) const {
    if (!ready) return Status::Error(StatusCode::kInvalidArgument, "dlib detector: Init() first");
    return face.CheckFrame(frame);
  }

  void Predict(const GrayView& frame, const FaceBox& box, Landmarks* out) {
    const long left = std::lround(box.left), top = std::lround(box.top);
    const long right = std::lround(box.left + box.width - 1);
    const long bottom = std::lround(box.top + box.height - 1);
    if (options.use_dlib_shape_predictor) {
      GrayViewImage img{&frame};
      const dlib::full_object_detection shape =
          dlib_predictor(img, dlib::rectangle(left, top, right, bottom));
      for (int i = 0; i < kPoints; ++i) {
        out->x_px[i] = static_cast<float>(shape.part(static_cast<unsigned long>(i)).x());
        out->y_px[i] = static_cast<float>(shape.part(static_cast<unsigned long>(i)).y());
      }
    } else if (compact) {
      compact_predictor.Predict(frame, left, top, right, bottom, out->x_px, out->y_px);
    } else {
      predictor.Predict(frame, left, top, right, bottom, out->x_px, out->y_px);
    }
    out->count = kPoints;
    for (int i = 0; i < kPoints; ++i) {
      const bool inside = out->x_px[i] >= 0 && out->y_px[i] >= 0 &&
                          out->x_px[i] <= frame.width - 1 && out->y_px[i] <= frame.height - 1;
      out->confidence[i] = inside ? 1.0f : 0.0f;
    }
    out->box = box;
    out->image_width = frame.width;
    out->image_height = frame.height;
    out->frame = frame.frame;
    out->time_s = frame.time_s;
  }

  const float* LastFeatures() const {
    return compact ? compact_predictor.last_features() : predictor.last_features().data();
  }
  size_t LastFeatureCount() const {
    return compact ? static_cast<size_t>(compact_predictor.last_feature_count())
                   : predictor.last_feature_count();
  }

  // Either model format, told apart by the file's first bytes.
  Status LoadModel() {
    const char* path = options.model_path.c_str();
    compact = IsShapeModelFile(path);
    if (!compact) return predictor.Load(options.model_path);
    if (options.use_dlib_shape_predictor) {
      return Status::Error(
          StatusCode::kInvalidArgument,
          "landmark model %s is a compact .myl; dlib's own predictor needs a dlib .dat", path);
    }
    size_t bytes = 0;
    MYOFACE_RETURN_IF_ERROR(ShapeModelFileArenaBytes(path, &bytes));
    compact_buffer.reset(new unsigned char[bytes]);
    compact_arena = std::make_unique<Arena>(compact_buffer.get(), bytes);
    const ShapeModel* model = nullptr;
    MYOFACE_RETURN_IF_ERROR(LoadShapeModelFile(path, compact_arena.get(), &model));
    if (model->num_points != kPoints) {
      return Status::Error(StatusCode::kCorrupt,
                           "landmark model %s has %d points; the iBUG-68 model is needed", path,
                           model->num_points);
    }
    return compact_predictor.Init(model, compact_arena.get());
  }

  FaceBox TrackedBox() const { return BoxOf(prev_x, prev_y); }

  // The box the track implies for landmarks x, y (the box's relation to them, box_*).
  FaceBox BoxOf(const float* x, const float* y) const {
    const ShapeFrame f = FrameOf(x, y, kPoints);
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
      have_ref_features = !options.use_dlib_shape_predictor && !ref_features.empty() &&
                          Normalise(LastFeatures(), ref_features.size(), ref_features.data());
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

  // A frame without a face: NaN points, confidence 0, no track.
  void NoFace(const GrayView& frame, Landmarks* out) {
    ++stats.no_face;
    tracking = false;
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
  }

  // Is the tracked box still in the frame? "Left the frame": its centre is outside, or
  // less than half of it is inside.
  static bool Inside(const FaceBox& box, const GrayView& frame) {
    const float cx = box.left + 0.5f * box.width, cy = box.top + 0.5f * box.height;
    const float ix =
        std::max(0.0f, std::min(box.left + box.width, static_cast<float>(frame.width)) -
                           std::max(box.left, 0.0f));
    const float iy =
        std::max(0.0f, std::min(box.top + box.height, static_cast<float>(frame.height)) -
                           std::max(box.top, 0.0f));
    return cx >= 0 && cy >= 0 && cx < frame.width && cy < frame.height &&
           ix * iy >= 0.5f * box.width * box.height;
  }

  // Predicts in the tracked box and runs the fit check; true = the track holds (out is
  // then the tracked frame, remembered). Leaves this frame's appearance in cur_features.
  bool TrackOnce(const GrayView& frame, const FaceBox& box, Landmarks* out) {
    if (!Inside(box, frame)) {
      ++stats.left_frame;
      return false;
    }
    Predict(frame, box, out);
    const ShapeFrame f = FrameOf(out->x_px, out->y_px, kPoints);
    last_error = AlignedShapeError(ref_x, ref_y, out->x_px, out->y_px, kPoints);
    const float scale_change = prev_scale > 0 ? std::fabs(f.scale / prev_scale - 1.0f) : 1.0f;
    // Appearance: the pixels the last cascade level sampled (anchored to the landmarks)
    // must still correlate with those at the last detection. The shape alone cannot
    // tell: on a blank image the predictor still returns a plausible face.
    bool looks_same = true;
    if (have_ref_features) {
      const size_t n = ref_features.size();
      last_correlation = 0;
      if (Normalise(LastFeatures(), n, cur_features.data())) {
        double c = 0;
        for (size_t i = 0; i < n; ++i) c += ref_features[i] * cur_features[i];
        last_correlation = static_cast<float>(c);
      }
      looks_same = last_correlation >= options.lost_appearance_correlation;
    }
    if (looks_same && last_error <= options.lost_shape_error &&
        scale_change <= options.lost_scale_change) {
      out->success = true;
      out->tracked = true;
      out->detection_score = last_score;  // the detection this track descends from
      Remember(*out, false);
      ++frames_since_detection;
      ++stats.tracked;
      return true;
    }
    ++stats.lost;
    return false;
  }

  // background_detection: hands this frame to the search thread if it is free. `out`
  // holds the frame's tracked landmarks when `for_track`.
  void AskSearch(const GrayView& frame, const Landmarks& out, bool for_track) {
    if (!worker.Submit(frame, have_last_box ? &last_box : nullptr, ticket)) return;
    ++stats.searches;
    frames_since_search = 0;
    search_for_track = for_track;
    search_track = track_id;
    if (for_track) {
      // The last prediction was of this frame (tracked or restarted): its appearance.
      std::copy(out.x_px, out.x_px + kPoints, search_x);
      std::copy(out.y_px, out.y_px + kPoints, search_y);
      search_box = BoxOf(search_x, search_y);
      search_have_features =
          !options.use_dlib_shape_predictor && !search_features.empty() &&
          Normalise(LastFeatures(), search_features.size(), search_features.data());
    }
  }

  // background_detection: a detection that agrees with the track. The references the fit
  // check compares against (shape, appearance) and the box's relation to the landmarks
  // become those of the searched frame, as if it had been detected there.
  void Refresh(const FaceSearch& s) {
    std::copy(search_x, search_x + kPoints, ref_x);
    std::copy(search_y, search_y + kPoints, ref_y);
    if (search_have_features)
      std::copy(search_features.begin(), search_features.end(), ref_features.begin());
    have_ref_features = search_have_features;
    const ShapeFrame f = FrameOf(search_x, search_y, kPoints);
    if (f.scale > 0) {
      box_w = s.box.width / f.scale;
      box_h = s.box.height / f.scale;
      box_dx = (s.box.left + 0.5f * s.box.width - f.cx) / f.scale;
      box_dy = (s.box.top + 0.5f * s.box.height - f.cy) / f.scale;
    }
    frames_since_detection = frames_since_search;
    last_score = s.score;
  }

  // One frame of Detect() with background_detection: reconcile a finished search, track,
  // and ask for a search when the track is lost, doubtful or due; never detect here.
  void TrackLive(const GrayView& frame, Landmarks* out) {
    ++frames_since_search;
    FaceSearch s;
    if (worker.Poll(&s) && s.ticket == ticket) {
      ++stats.detections;
      if (s.near) ++stats.found_near;
      if (!s.found) {
        ++stats.search_misses;
      } else if (tracking && search_for_track && search_track == track_id &&
                 Iou(search_box, s.box) >= options.agree_iou) {
        // Compared with the track's box on the frame that was searched, not on this one:
        // a search takes frames (many on a slow board), and a face that moved meanwhile
        // made every detection "disagree" and restart the track from an old box.
        ++stats.refreshed;
        Refresh(s);
      } else {
        // No track, or a box elsewhere: restart tracking from it, on this frame.
        ++stats.restarts;
        ++track_id;
        ++ticket;
        Predict(frame, s.box, out);
        out->success = true;
        out->tracked = false;
        out->detection_score = s.score;
        last_score = s.score;
        Remember(*out, true);
        last_box = s.box;
        have_last_box = true;
        // The box is of an older frame than these landmarks: the face moved in between,
        // so the box's relation to them (the next tracked boxes) is off by that motion.
        // A search of this very frame follows at once; when it agrees it refreshes the
        // relation from one frame's box and landmarks.
        AskSearch(frame, *out, true);
        return;
      }
    }
    if (tracking) {
      const FaceBox box = TrackedBox();
      if (TrackOnce(frame, box, out)) {
        last_box = box;
        have_last_box = true;
        const bool doubtful =
            (have_ref_features && last_correlation < options.doubtful_appearance_correlation) ||
            last_error > options.doubtful_shape_error;
        if (doubtful) ++stats.doubtful;
        const bool due =
            options.redetect_every > 0 && frames_since_detection >= options.redetect_every;
        if (due || (doubtful && frames_since_search >= options.min_search_interval)) {
          AskSearch(frame, *out, true);
        }
        return;
      }
      // Lost: the next searches start near where it was.
      last_box = box;
      have_last_box = true;
    }
    NoFace(frame, out);
    AskSearch(frame, *out, false);
  }

  // One frame of Detect(): track, or detect (here or ahead) when tracking cannot serve it.
  void Track(const GrayView& frame, Landmarks* out) {
    const bool scheduled =
        options.redetect_every > 0 && frames_since_detection >= options.redetect_every;
    if (tracking && !scheduled) {
      if (TrackOnce(frame, TrackedBox(), out)) return;
    }
    // Full detection: computed ahead on another thread when it was, else here. Both give
    // the same box and score (a detection depends on the pixels and the options only).
    ++stats.detections;
    FaceDetection det;
    bool have = false;
    if (ahead && ahead->Take(frame, &det)) {
      have = det.frame == frame.frame && det.width == frame.width && det.height == frame.height &&
             det.digest == FrameDigest(frame);
      ++(have ? stats.detections_ahead : stats.ahead_rejected);
    }
    if (!have) {
      det = FaceDetection{};
      int n = 0;
      // The frame was checked by Detect(); a failure here finds no face.
      if (!face.DetectFaces(frame, &det.box, &det.score, 1, &n).ok()) n = 0;
      det.found = n > 0;
    }
    if (!det.found) {
      NoFace(frame, out);
      return;
    }
    Predict(frame, det.box, out);
    out->success = true;
    out->tracked = false;
    out->detection_score = det.score;
    last_score = out->detection_score;
    Remember(*out, true);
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
    return Status::Error(StatusCode::kInvalidArgument, "dlib detector: max size %dx%d", max_width,
                         max_height);
  }
  const auto load_start = std::chrono::steady_clock::now();
  MYOFACE_RETURN_IF_ERROR(m.LoadModel());
  m.model_load_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - load_start).count();
  if (m.options.use_dlib_shape_predictor) {
    // dlib reports failures by exception; they stop here, as Status.
    try {
      dlib::deserialize(m.options.model_path) >> m.dlib_predictor;
    } catch (const std::exception& e) {
      return Status::Error(StatusCode::kNotFound, "dlib shape predictor %s cannot be loaded: %s",
                           m.options.model_path.c_str(), e.what());
    }
  }
  MYOFACE_RETURN_IF_ERROR(
      m.face.Init(max_width, max_height, m.options.detect_max_width, m.options.detect_threshold));
  m.ref_features.assign(m.LastFeatureCount(), 0.0f);
  m.cur_features.assign(m.LastFeatureCount(), 0.0f);
  m.search_features.assign(m.LastFeatureCount(), 0.0f);
  if (m.options.background_detection) {
    MYOFACE_RETURN_IF_ERROR(m.worker.Init(max_width, max_height, m.options.detect_max_width,
                                          m.options.detect_threshold));
  }
  m.stats = DlibDetectorStats{};
  m.tracking = false;
  m.have_last_box = false;
  m.ready = true;
  return Status::Ok();
}

Status DlibLandmarkDetector::DetectFaces(const GrayView& frame, FaceBox* boxes, float* scores,
                                         int capacity, int* count) {
  *count = 0;
  if (!impl_->ready)
    return Status::Error(StatusCode::kInvalidArgument, "dlib detector: Init() first");
  return impl_->face.DetectFaces(frame, boxes, scores, capacity, count);  // checks the frame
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
  if (m.options.background_detection) {
    m.TrackLive(frame, out);
    return Status::Ok();
  }
  m.Track(frame, out);
  if (m.ahead) {
    // The frame the next scheduled detection falls on, if the track holds: the check at
    // the top of Track() fires once frames_since_detection (as it is now, +1 per tracked
    // frame) reaches redetect_every. Without a track, every frame detects.
    const int every = m.options.redetect_every;
    uint64_t next = frame.frame + 1;
    if (m.tracking && every > 0)
      next += static_cast<uint64_t>(std::max(0, every - m.frames_since_detection));
    m.ahead->Schedule(next);
  }
  return Status::Ok();
}

void DlibLandmarkDetector::Reset() {
  impl_->tracking = false;
  impl_->have_last_box = false;
  ++impl_->ticket;  // a search in flight is of the old stream: its result is dropped
}

void DlibLandmarkDetector::WaitForSearch() {
  if (impl_->options.background_detection) impl_->worker.WaitUntilDone();
}

const DlibDetectorStats& DlibLandmarkDetector::stats() const { return impl_->stats; }

double DlibLandmarkDetector::model_load_seconds() const { return impl_->model_load_s; }
bool DlibLandmarkDetector::background_detection() const {
  return impl_->options.background_detection;
}

float DlibLandmarkDetector::last_appearance_correlation() const { return impl_->last_correlation; }

void DlibLandmarkDetector::set_redetect_every(int frames) {
  impl_->options.redetect_every = frames;
}

void DlibLandmarkDetector::set_detect_threshold(double threshold) {
  impl_->options.detect_threshold = threshold;
  impl_->face.set_threshold(threshold);
  impl_->worker.set_threshold(threshold);
}

void DlibLandmarkDetector::set_detection_ahead(DetectionAhead* ahead) { impl_->ahead = ahead; }

void DlibLandmarkDetector::attach_detection_ahead(DetectionAhead* stage) {
  impl_->attached = stage;
}

void DlibLandmarkDetector::BeginPipelinedRun(uint64_t next_frame) {
  if (!impl_->attached) return;
  impl_->attached->Start(next_frame);
  impl_->ahead = impl_->attached;
}

void DlibLandmarkDetector::EndPipelinedRun() {
  if (!impl_->attached || impl_->ahead != impl_->attached) return;
  impl_->ahead = nullptr;
  impl_->attached->Stop();
}

uint64_t DlibLandmarkDetector::detections() const { return impl_->stats.detections; }
uint64_t DlibLandmarkDetector::detections_ahead() const { return impl_->stats.detections_ahead; }

void DlibLandmarkDetector::PrintSummary(std::FILE* out) const {
  const DlibDetectorStats& d = impl_->stats;
  if (impl_->options.background_detection) {
    // Live source: every detection ran on the detector's own thread.
    std::fprintf(
        out,
        "face detections: %llu, all on the detector's thread (asked %llu: "
        "%llu found near the last face, %llu found nothing; %llu agreed with the track "
        "and refreshed it, %llu restarted it; %llu doubtful tracked frames)\n",
        static_cast<unsigned long long>(d.detections), static_cast<unsigned long long>(d.searches),
        static_cast<unsigned long long>(d.found_near),
        static_cast<unsigned long long>(d.search_misses),
        static_cast<unsigned long long>(d.refreshed), static_cast<unsigned long long>(d.restarts),
        static_cast<unsigned long long>(d.doubtful));
    return;
  }
  std::fprintf(out, "face detections: %llu", static_cast<unsigned long long>(d.detections));
  if (impl_->attached) {
    std::fprintf(out, ", %llu computed ahead ",
                 static_cast<unsigned long long>(d.detections_ahead));
    impl_->attached->PrintSummary(out);
  }
  std::fprintf(out, "\n");
}

bool DlibSupportBuiltIn() { return true; }

}  // namespace myoface::platform
