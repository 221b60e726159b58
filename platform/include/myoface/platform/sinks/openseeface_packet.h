#pragma once
// The OpenSeeFace tracking packet: little-endian binary, 1 785 bytes per face, several
// faces concatenated in one datagram. Field order (what OpenSeeFace's facetracker.py
// sends and its Unity/OpenSee.cs reads):
//   f64 time, i32 id, f32 width, f32 height, f32 right_eye_open, f32 left_eye_open,
//   u8 success, f32 pnp_error, f32 quaternion[4], f32 euler[3] (deg),
//   f32 translation[3], f32 confidence[68], 68 x (f32 column, f32 row) landmarks,
//   70 x (f32 x, f32 -y, f32 -z) 3D points, f32 features[14].
// facetracker.py writes each landmark as (y, x) of its own arrays, whose [:, 0] is the
// image row: the column goes first. The 68 points are OpenSeeFace's 66 (iBUG-68 without
// the inner mouth corners 60 and 64, in its own order) and the two pupils; the 70 3D
// points add the two eyeball centres. openseeface_encoder.h has the index map.
#include <cstddef>
#include <cstdint>

#include "myoface/core/status.h"

namespace myoface::sinks {

constexpr std::size_t kOpenSeeFaceFaceBytes = 1785;
constexpr int kOpenSeeFaceLandmarks = 68;
constexpr int kOpenSeeFacePoints3d = 70;
constexpr int kOpenSeeFaceFeatures = 14;
/// Faces one decoded datagram may carry.
constexpr int kOpenSeeFaceMaxFaces = 8;

/// Feature order on the wire.
enum OpenSeeFaceFeature : int {
  kOsfEyeL = 0,
  kOsfEyeR,
  kOsfEyebrowSteepnessL,
  kOsfEyebrowUpDownL,
  kOsfEyebrowQuirkL,
  kOsfEyebrowSteepnessR,
  kOsfEyebrowUpDownR,
  kOsfEyebrowQuirkR,
  kOsfMouthCornerUpDownL,
  kOsfMouthCornerInOutL,
  kOsfMouthCornerUpDownR,
  kOsfMouthCornerInOutR,
  kOsfMouthOpen,
  kOsfMouthWide,
};
/// Names of the 14 features, in wire order ("eye_l", ..., "mouth_wide").
extern const char* const kOpenSeeFaceFeatureNames[kOpenSeeFaceFeatures];

/// One face of the packet, in the packet's own conventions.
struct OpenSeeFaceFace {
  double time = 0;
  int32_t id = 0;
  float width = 0, height = 0;
  float right_eye_open = 0, left_eye_open = 0;  ///< 1 open .. 0 closed.
  uint8_t success = 0;
  float pnp_error = 0;
  float quaternion_xyzw[4] = {0, 0, 0, 1};
  float euler_deg[3] = {};  ///< cv2.RQDecomp3x3 angles of the rotation matrix (deg).
  float translation[3] = {};
  float confidence[kOpenSeeFaceLandmarks] = {};
  float landmark_x[kOpenSeeFaceLandmarks] = {};       ///< Column, px (sent first).
  float landmark_y[kOpenSeeFaceLandmarks] = {};       ///< Row, px.
  float points3d_wire[kOpenSeeFacePoints3d][3] = {};  ///< As on the wire: (x, -y, -z).
  float features[kOpenSeeFaceFeatures] = {};
};

/// Serialises one face into exactly kOpenSeeFaceFaceBytes at `out` (little-endian).
void WriteOpenSeeFaceFace(const OpenSeeFaceFace& face, uint8_t* out);

/// Decodes a datagram of one or more faces. Rejects (kParseError with the reason) an
/// empty datagram, a size that is not a multiple of 1 785, more than `max_faces` faces,
/// a success byte other than 0/1, and any non-finite number (naming the field).
Status DecodeOpenSeeFace(const uint8_t* data, std::size_t size, OpenSeeFaceFace* faces,
                         int max_faces, int* num_faces);

}  // namespace myoface::sinks
