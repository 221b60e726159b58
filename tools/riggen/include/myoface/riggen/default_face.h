#pragma once
// The project's own default face rig, made procedurally: a symmetric full face (mesh,
// eyeballs, mouth cavity), ~30 Waters muscles with FACS action units, the 68 iBUG-68
// landmarks plus MPEG-4 FDP points, and the FACS-prototype expressions. Deterministic:
// the same parameters always give bit-identical output. See docs/muscles.md.
//
// Frame: model x to the viewer's right (the subject's left), y up, z towards the viewer
// (out of the face); origin at the nose base (subnasale); units millimetres.
#include <string>

#include "myoface/core/status.h"
#include "myoface/runtime/rig_source.h"

namespace myoface::riggen {

/// Every figure the generator uses (anthropometric positions in mm, mesh resolution).
/// The defaults produce the committed models/default rig.
struct DefaultFaceParams {
  int columns = 55;             ///< Grid columns around the face (odd: one on the midline).
  int rows_chin_to_mouth = 15;  ///< Grid rows from the chin edge to the stomion.
  int rows_mouth_to_eye = 24;   ///< Rows from the stomion to the eye fissure line.
  int rows_eye_to_top = 18;     ///< Rows from the eye fissure line to the forehead edge.
  double side_angle_deg = 96;   ///< How far the mask wraps around the head (0 = midline).
  double side_depth = 80;       ///< Depth from the face front to the mask's side edge.

  double chin_y = -74;    ///< Gnathion (chin bottom) height.
  double gonion_y = -40;  ///< Lower edge of the mask at the side (jaw angle).
  double mouth_y = -22;   ///< Stomion (lip contact line) height.
  double eye_y = 37;      ///< Height of the eye fissure line (lid contact when closed).
  double top_y = 108;     ///< Forehead edge.

  double eye_x = 31;            ///< Eye centre distance from the midline (IPD 62).
  double eye_half_width = 13;   ///< Half the palpebral fissure length.
  double upper_lid_open = 6.5;  ///< Upper lid margin above the fissure line at neutral.
  double lower_lid_open = 3.5;  ///< Lower lid margin below it.
  double lid_radius = 14;       ///< Lid surface: ellipsoid of revolution about x, radius...
  double lid_length = 20;       ///< ...and semi-axis along x (keeps the lids on it when rotating).
  double eyeball_radius = 13;   ///< Eyeball sphere (just behind the lids).
  int eyeball_rings = 8;        ///< Latitude rings of each eyeball.
  int eyeball_segments = 16;    ///< Longitude segments of each eyeball.

  double mouth_half_width = 25;  ///< Half the mouth width (cheilion to cheilion 50).
  double lip_gap = 0.6;          ///< Neutral half-gap of the lips at the centre.

  double jaw_pivot_y = 8;         ///< Temporomandibular joint axis height...
  double jaw_pivot_z = -78;       ///< ...and depth (the axis runs along x).
  double jaw_degrees = 20;        ///< Jaw rotation per unit contraction (range 0..1).
  double lid_raise_degrees = 20;  ///< Lower-lid rotation per unit of lid_tightener (AU7): at 1 the
                                  ///< lower margin rises ~4 mm, halving the opening.
};

/// Builds the default rig into `out` (replaced). Fails only on parameters that cannot
/// make a valid mesh (e.g. an even column count), naming the parameter.
Status GenerateDefaultFace(const DefaultFaceParams& params, RigSource* out);

/// Generates the rig and writes `<dir>/face.obj` and `<dir>/rig.json` (JSON refers to
/// the OBJ by relative path), using the rig JSON writer of tools/rigc.
Status WriteDefaultFace(const DefaultFaceParams& params, const std::string& dir);

}  // namespace myoface::riggen
