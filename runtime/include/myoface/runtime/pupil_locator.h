#pragma once
// PupilLocator: the centre of each pupil from the frame itself, by the image-gradient
// method of Timm & Barth, "Accurate eye centre localisation by means of gradients"
// (VISAPP 2011): the centre c maximises the mean of max(0, d_i . g_i)^2 over the eye
// region's strong gradients, d_i the unit vector from c to pixel i and g_i the unit
// intensity gradient there (the iris edge's gradients all point away from its centre),
// weighted by the darkness at c. Each eye's region is given by its six iBUG-68 points and
// resampled to a small fixed patch, so the cost does not grow with the image and no
// frame allocates (the buffers are members). docs/solver.md, "Eyes and gaze".
#include "myoface/core/landmarks.h"
#include "myoface/runtime/gray_view.h"

namespace myoface {

class PupilLocator {
 public:
  /// Patch the eye region is resampled to: this many columns across the eye's corners,
  /// rows in proportion up to kMaxPatchRows.
  static constexpr int kPatchColumns = 32;
  static constexpr int kMaxPatchRows = 24;

  /// Finds both pupils in `image` within the eye regions of `lm` (68 iBUG points, as
  /// detected in that image) and writes lm->pupil_found / pupil_x_px / pupil_y_px. An eye
  /// whose points are missing, whose region leaves the image or is (nearly) closed, or
  /// whose region has too few strong gradients is marked not found.
  void Locate(const GrayView& image, Landmarks* lm);

 private:
  bool LocateEye(const GrayView& image, const Landmarks& lm, int first_point, float* x, float* y);
  float Objective(int cx, int cy) const;

  static constexpr int kPatchPixels = kPatchColumns * kMaxPatchRows;
  int rows_ = 0;
  float patch_[kPatchPixels] = {};              // resampled grey levels
  float smooth_[kPatchPixels] = {};             // 3 x 3 binomial blur of patch_
  unsigned char candidate_[kPatchPixels] = {};  // inside the eye's outline
  // Strong gradients: position and unit direction.
  int num_gradients_ = 0;
  float gx_[kPatchPixels] = {}, gy_[kPatchPixels] = {};
  float px_[kPatchPixels] = {}, py_[kPatchPixels] = {};
};

}  // namespace myoface
