#pragma once
// EyeEstimator: per-eye openness normalised to the person's own range, and gaze relative
// to the head from the pupil centres a PupilLocator found in the image (docs/solver.md,
// "Eyes and gaze"). Phases: Init() reads the model's eye geometry; Update() runs per frame
// after the head pose is known and never allocates.
#include "myoface/core/face_state.h"
#include "myoface/core/landmarks.h"
#include "myoface/core/status.h"
#include "myoface/solver/solver_config.h"
#include "myoface/solver/solver_model.h"

namespace myoface {

/// Eye openness and gaze per eye. Not thread-safe; one per solver.
class EyeEstimator {
 public:
  /// Reads the eye points (iBUG 36-47) and pupil points of `model`. Eyes whose points the
  /// model lacks are reported with the FaceState defaults. Does not keep `model`.
  Status Init(const SolverModel& model, const EyeConfig& config);

  /// Forgets the person's range (the next frames start from the model's).
  void Reset();

  /// Fills state->eye_left / eye_right from `lm` and state->pose (a solved frame), dt
  /// seconds after the previous Update.
  void Update(const Landmarks& lm, float dt, FaceState* state);

  /// The raw aperture (lid gap / eye width, in the face's plane) of the last Update and
  /// the auto-ranged open / closed levels, [0] left [1] right (tests, diagnostics).
  float aperture(int eye) const { return eyes_[eye].aperture; }
  float open_level(int eye) const { return eyes_[eye].open_ref; }
  float closed_level(int eye) const { return eyes_[eye].closed_ref; }

 private:
  struct Eye {
    bool usable = false;
    int inner = 0, outer = 0;          // iBUG corners
    int upper[2] = {}, lower[2] = {};  // iBUG lid points, paired top/bottom
    float model_aperture = 0;          // the rig's neutral aperture
    float centre_from_mid[3] = {};     // eyeball centre - corner midpoint, model units
    float radius = 0;                  // eyeball radius, model units
    float aperture = 0, open_ref = 0, closed_ref = 0;
  };
  void UpdateEye(Eye& eye, int side, const Landmarks& lm, const float A_inv[4], float dt,
                 const float R[9], float scale, EyeState* out);

  EyeConfig config_;
  Eye eyes_[2];
  float seen_s_ = 0;
};

}  // namespace myoface
