#pragma once
// The compact landmark model (.myl, written by `myoface compile-landmarks`) and its
// predictor. The model is dlib's shape_predictor cascade (an ensemble of regression trees,
// Kazemi & Sullivan 2014) with integer split thresholds and leaves quantised with one scale
// per tree; the predictor evaluates it as dlib's shape_predictor does (dlib/image_processing/
// shape_predictor.h), reading the file in place from one arena and allocating nothing per
// call. Standard library only: this builds and runs without dlib.
//
// Phases: ShapeModelFileArenaBytes() sizes the arena; LoadShapeModelFile() reads and checks
// the file into it (every count, offset, index and value, and the CRC);
// ShapePredictor::Init() places its scratch in the same arena; Predict() runs per frame.
#include <cstddef>
#include <cstdint>

#include "myoface/core/status.h"
#include "myoface/runtime/arena.h"
#include "myoface/runtime/gray_view.h"

namespace myoface::platform {

/// One split node of a regression tree: go to the left child when
/// pixel[idx1] - pixel[idx2] > thresh (8-bit pixels, integer threshold).
struct ShapeSplit {
  uint16_t idx1;
  uint16_t idx2;
  int16_t thresh;
  uint16_t zero;  ///< 0
};

/// A loaded, checked model: views into the arena block that holds the file.
struct ShapeModel {
  int num_points = 0;                  ///< landmarks (68)
  int num_levels = 0;                  ///< cascade levels
  int trees_per_level = 0;             ///< trees in every level
  int tree_depth = 0;                  ///< splits on every path; a tree has 2^depth leaves
  int features_per_level = 0;          ///< pixels sampled per level
  int leaf_bits = 0;                   ///< 8 or 16: leaves are int8 or int16 times a per-tree scale
  const float* mean_shape = nullptr;   ///< 2 * num_points, (x, y) in box units (0..1)
  const uint16_t* anchors = nullptr;   ///< levels * features: landmark of each feature pixel
  const float* deltas = nullptr;       ///< levels * features * 2: offset from the anchor
  const ShapeSplit* splits = nullptr;  ///< levels * trees * (2^depth - 1), breadth first
  const float* leaf_scales = nullptr;  ///< levels * trees
  const void* leaves = nullptr;        ///< levels * trees * 2^depth * 2 * num_points values
  std::size_t file_bytes = 0;          ///< size of the .myl file
};

/// Arena bytes LoadShapeModelFile() and ShapePredictor::Init() together need for the file
/// at `path` (reads only its header).
Status ShapeModelFileArenaBytes(const char* path, std::size_t* bytes);

/// Reads the .myl file at `path` into `arena` and checks it. On failure the arena is left
/// as it was and `*out` is null; the message names the file, the field and the rule.
Status LoadShapeModelFile(const char* path, Arena* arena, const ShapeModel** out);

/// Checks a .myl image already in memory (16-byte aligned, `size` bytes) and describes it
/// in `*out`, which points into `blob` (no copy). For the compiler's self-check and tests.
Status BindShapeModel(const void* blob, std::size_t size, ShapeModel* out);

/// True when the file at `path` starts with the .myl magic (false also when unreadable).
bool IsShapeModelFile(const char* path);

/// Evaluates a ShapeModel. Not thread-safe: one predictor per thread.
class ShapePredictor {
 public:
  /// Places the scratch buffers in `arena` (prepare phase). `model` must outlive this.
  Status Init(const ShapeModel* model, Arena* arena);

  /// The shape in the box (left, top, right, bottom: dlib's inclusive rectangle), as
  /// sub-pixel coordinates (dlib rounds its points to integers; these are the values
  /// before that rounding). `x` and `y` hold num_points each. No allocation.
  void Predict(const GrayView& image, long left, long top, long right, long bottom, float* x,
               float* y);

  /// The pixel values the last cascade level sampled in the last Predict() (an appearance
  /// signature anchored to the landmarks; the tracker's fit check correlates it).
  const float* last_features() const { return last_features_; }
  int last_feature_count() const { return model_ ? model_->features_per_level : 0; }

  /// SSE2 / NEON leaf accumulation (default) or the plain C++ loop: for the benchmark's
  /// side-by-side figure; both give the same sums up to float rounding.
  void set_simd(bool on) { simd_ = on; }

  /// Scratch bytes Init() takes from the arena for a model of `points` landmarks and
  /// `features` pixels per level (including alignment padding).
  static std::size_t ScratchBytes(int points, int features);

 private:
  void SampleLevel(const GrayView& image, int level, double ox, double oy, double sx, double sy);

  const ShapeModel* model_ = nullptr;
  float* shape_ = nullptr;          // current shape, 2P
  double* mean_centred_ = nullptr;  // mean shape minus its centroid, 2P
  double mean_norm_ = 0;            // sum of squared centred mean coordinates
  bool simd_ = true;
  int16_t* pixels_ = nullptr;       // this level's sampled pixels, F
  float* last_features_ = nullptr;  // the last level's, as floats, F
};

}  // namespace myoface::platform
