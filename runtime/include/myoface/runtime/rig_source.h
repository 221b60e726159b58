#pragma once
// RigSource: the source form of a rig in memory (host side: uses std::vector/std::string).
// The JSON loader (tools/rigc) and the Parke–Waters importer fill it; CompileRig() turns it
// into the compiled .myo blob that the board loads. See docs/model-format.md.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "myoface/runtime/muscle_kernels.h"
#include "myoface/runtime/muscle_kind.h"

namespace myoface {

using Vec3f = std::array<float, 3>;

/// A named set of vertices with weights in 0..1.
struct VertexGroupSource {
  std::string name;
  std::vector<std::pair<uint32_t, float>> members;  ///< (vertex index, weight)
};

/// One muscle's definition. Which fields matter depends on `kind`.
struct MuscleSource {
  std::string name;
  MuscleKind kind = MuscleKind::kLinear;
  float range_lo = 0.0f, range_hi = 1.0f;
  std::vector<int> action_units;  ///< FACS AU numbers this muscle produces.
  std::string mirror_of;          ///< Left/right twin, or empty.
  std::string group;              ///< Vertex group name, or empty.
  GroupMode group_mode = GroupMode::kNone;
  // linear, geoface, radial
  Vec3f attachment{};    ///< V1 / A: bone end (linear, geoface), start (radial).
  Vec3f insertion{};     ///< V2 / I: skin end (linear, geoface), end (radial).
  float zone_deg = 0;    ///< Omega (linear, geoface).
  float fall_start = 0;  ///< Rs / fs (linear, geoface).
  float fall_end = 0;    ///< Rf / fe (linear, geoface).
  float radius = 0;      ///< r_i (radial).
  // sphincter
  Vec3f center{};
  Vec3f axis_x{};
  Vec3f normal{};
  float semi_a = 0, semi_b = 0;
  // rotation
  Vec3f pivot{};
  Vec3f axis{};
  float degrees_per_unit = 0;
};

/// A mesh vertex chosen as a facial feature point.
struct FeaturePointSource {
  std::string name;
  uint32_t vertex = 0;
  int ibug = -1;       ///< iBUG-68 landmark number 0..67, or -1.
  std::string fdp;     ///< MPEG-4 FDP label ("3.5"), or empty.
  bool rigid = false;  ///< Does not move with expression (weighted up in the pose fit).
};

/// A named expression: contraction per muscle (by name; absent = 0).
struct ExpressionSource {
  std::string name;
  std::vector<std::pair<std::string, float>> contractions;
};

/// The whole rig in source form.
struct RigSource {
  std::string name;
  std::string units;
  std::vector<Vec3f> vertices;  ///< Neutral positions.
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<VertexGroupSource> groups;
  std::vector<MuscleSource> muscles;
  std::vector<FeaturePointSource> feature_points;
  std::vector<ExpressionSource> expressions;
};

/// Copies the geometric fields of a source muscle into MuscleParams (muscle_kernels.h):
/// the compiled rig stores them verbatim.
MuscleParams MuscleParamsFrom(const MuscleSource& m);

}  // namespace myoface
