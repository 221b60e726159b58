#pragma once
// CompileShapeModel: a dlib-format shape predictor (.dat, e.g. Debian's
// shape_predictor_68_face_landmarks.dat or one trained with dlib's train_shape_predictor)
// into the compact model (.myl) that ShapePredictor runs. Read with dlib's own
// deserialisation; host side (the board only needs the result). `myoface compile-landmarks`.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "myoface/core/status.h"

namespace myoface::platform {

/// How to encode the leaves.
struct ShapeModelCompileOptions {
  /// 8: int8 with one scale per tree (default; about a quarter of dlib's float leaves);
  /// 16: int16 with one scale per tree (half).
  int leaf_bits = 8;
};

/// What the compiler read and wrote.
struct ShapeModelCompileReport {
  int points = 0, levels = 0, trees_per_level = 0, tree_depth = 0, features_per_level = 0;
  std::size_t bytes = 0;       ///< size of the .myl
  double max_leaf_error = 0;   ///< largest |dequantised - dlib| leaf value, box units
  double mean_leaf_error = 0;  ///< mean of the same, box units
  int clamped_thresholds = 0;  ///< split thresholds outside -256..255 (always or never true)
};

/// Reads `dat_path` with dlib's deserialisation and builds the .myl image in `out`, then
/// checks it with the runtime loader. Fails with a message naming what does not fit the
/// format (trees of unequal depth, levels with different tree or feature counts, ...).
Status CompileShapeModel(const std::string& dat_path, const ShapeModelCompileOptions& options,
                         std::vector<uint8_t>* out, ShapeModelCompileReport* report);

/// Writes `bytes` to `path` whole or not at all (a temporary file renamed over it).
Status WriteShapeModelFile(const std::string& path, const std::vector<uint8_t>& bytes);

}  // namespace myoface::platform
