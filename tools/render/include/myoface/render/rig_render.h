#pragma once
// Rendering a loaded rig: poses it with the runtime's Deformer, colours it (skin; lips
// inside the iBUG 48-59 contour; the separate eyeball components white with an iris
// around their pupil feature point; other separate components, like a mouth cavity,
// dark), and draws optional wireframe, muscle
// and feature-point overlays. Also tiles several expressions into a labelled contact sheet.
#include <cstdint>
#include <string>
#include <vector>

#include "myoface/core/status.h"
#include "myoface/render/rasterizer.h"
#include "myoface/runtime/rig.h"

namespace myoface::render {

/// How to draw one rig image.
struct RigRenderOptions {
  int width = 512;  ///< Image size in pixels.
  int height = 512;
  double yaw_deg = 0;    ///< Head turn (positive: the face turns to its left).
  double pitch_deg = 0;  ///< Head tilt (positive: up).
  double fill = 0.9;     ///< Fraction of the image the neutral mesh spans.
  /// Both eyeballs turned about their centres, relative to the head: yaw positive to the
  /// subject's left, pitch positive up (the FaceState gaze convention).
  double gaze_yaw_deg = 0;
  double gaze_pitch_deg = 0;
  bool wireframe = false;       ///< Draw visible triangle edges.
  bool muscles = false;         ///< Draw each muscle (linear: attachment -> insertion line).
  bool feature_points = false;  ///< Draw the feature points (rigid ones blue, others green).
};

/// Base colour (0..1) of every vertex of `rig`, as described above.
std::vector<float> RigVertexColors(const Rig& rig);

/// Renders `rig` posed with contractions `c` [num_muscles] (null: neutral) into `out`.
/// The view is fitted to the neutral mesh, so poses of one rig line up.
Status RenderRig(const Rig& rig, const float* c, const RigRenderOptions& opt, RgbImage* out);

/// Largest contact sheet rendered (pixels): 8192 x 8192, 192 MB of RGB.
constexpr int64_t kMaxContactSheetPixels = int64_t{1} << 26;

/// Renders one tile per named expression (`names`, each a rig expression), `columns` per
/// row, each `tile` pixels square with its name underneath. Unknown names and sheets
/// larger than kMaxContactSheetPixels fail before anything is allocated.
Status RenderContactSheet(const Rig& rig, const std::vector<std::string>& names, int columns,
                          int tile, const RigRenderOptions& opt, RgbImage* out);

}  // namespace myoface::render
