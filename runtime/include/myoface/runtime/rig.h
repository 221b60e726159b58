#pragma once
// Rig: the read-only view of a compiled rig loaded into an arena (see rig_loader.h).
// Every array points into the arena; the records below are the exact little-endian
// layout of the .myo sections (docs/model-format.md, "Compiled form (.myo)"), so loading
// is a checked copy and nothing is rebuilt or allocated.
#include <cstddef>
#include <cstdint>

#include "myoface/core/limits.h"
#include "myoface/core/status.h"
#include "myoface/runtime/arena.h"
#include "myoface/runtime/muscle_kernels.h"
#include "myoface/runtime/muscle_kind.h"

namespace myoface {

/// Format limits of a rig beyond limits.h (they bound the compiled form's sections).
constexpr uint32_t kMaxRigVertices = 1u << 20;
/// Triangles in one rig.
constexpr uint32_t kMaxRigTriangles = 1u << 21;
/// FACS action units one muscle may list.
constexpr int kMaxAusPerMuscle = 8;
/// Bytes of the rig's `units` string, including the NUL.
constexpr int kMaxUnitsBytes = 16;
/// Bytes of an MPEG-4 FDP label ("10.10"), including the NUL.
constexpr int kMaxFdpBytes = 8;
/// Vertex groups in one rig source.
constexpr int kMaxVertexGroups = 64;

/// One non-zero entry of an influence table: the displacement of `vertex` for one unit of
/// contraction (group weight already applied). 16 bytes, so a table streams cleanly.
struct InfluenceEntry {
  uint32_t vertex;
  float d[3];
};
static_assert(sizeof(InfluenceEntry) == 16, "InfluenceEntry is a file record");

/// A vertex and its weight: rotation tables and the per-muscle group lists.
struct VertexWeight {
  uint32_t vertex;
  float weight;
};
static_assert(sizeof(VertexWeight) == 8, "VertexWeight is a file record");

/// A muscle of a compiled rig.
struct RigMuscle {
  char name[kMaxNameBytes];       ///< NUL-terminated.
  MuscleParams params;            ///< Kind and geometry (the source definition).
  float range_lo;                 ///< Lower bound of the contraction.
  float range_hi;                 ///< Upper bound of the contraction.
  int32_t mirror;                 ///< Index of the left/right twin, or -1.
  uint32_t num_aus;               ///< Entries used in `aus`.
  int32_t aus[kMaxAusPerMuscle];  ///< FACS action units this muscle produces.
  GroupMode group_mode;           ///< How the group restricts the muscle.
  uint32_t group_begin;           ///< First entry of its group list (Rig::group_weights).
  uint32_t group_count;           ///< Entries in its group list (0 without a group).
  uint32_t table_begin;           ///< First entry in the influence or rotation table.
  uint32_t table_count;           ///< Entries of its table.
};

/// The bound of a contraction range [lo, hi] with the larger magnitude (hi on ties), 1 if
/// both are 0: the contraction that a normalised value of 1 means, in the glTF export's
/// morph weights and the streams' normalised contractions alike (one rule for both).
inline float ContractionFarBound(float lo, float hi) {
  const float far = (lo < 0 ? -lo : lo) > (hi < 0 ? -hi : hi) ? lo : hi;
  return far != 0.0f ? far : 1.0f;
}
/// ContractionFarBound of muscle `m`'s range.
inline float MuscleFarBound(const RigMuscle& m) {
  return ContractionFarBound(m.range_lo, m.range_hi);
}

/// A feature point of a compiled rig.
struct RigFeaturePoint {
  char name[kMaxNameBytes];  ///< NUL-terminated.
  uint32_t vertex;           ///< Vertex index.
  int32_t ibug;              ///< iBUG-68 landmark number, or -1.
  char fdp[kMaxFdpBytes];    ///< MPEG-4 FDP label, "" when none.
  uint32_t rigid;            ///< 1: does not move with expression.
};

/// An expression of a compiled rig (its contractions are Rig::expression_contractions).
struct RigExpression {
  char name[kMaxNameBytes];  ///< NUL-terminated.
};

class Rig;
/// Defined in rig_loader.h; the only way to make a Rig.
Status LoadRig(const void* blob, std::size_t size, Arena* arena, const Rig** out);

/// Read-only view of a loaded rig. Indices passed to accessors must be in range (checked
/// with assert only: loading already validated every stored index).
class Rig {
 public:
  /// Rig name.
  const char* name() const { return name_; }
  /// Units of the coordinates (documentation only).
  const char* units() const { return units_; }

  /// Vertex count V.
  uint32_t num_vertices() const { return num_vertices_; }
  /// Neutral vertex positions, xyz interleaved [V*3].
  const float* neutral_xyz() const { return vertices_; }
  /// Triangle count T.
  uint32_t num_triangles() const { return num_triangles_; }
  /// Triangle vertex indices [T*3].
  const uint32_t* triangles() const { return triangles_; }

  /// Muscle count M.
  int num_muscles() const { return num_muscles_; }
  /// Muscle i (rig order = contraction vector order).
  const RigMuscle& muscle(int i) const { return muscles_[i]; }
  /// Index of the muscle named `name`, or -1.
  int FindMuscle(const char* name) const;

  /// Feature point count.
  int num_feature_points() const { return num_feature_points_; }
  /// Feature point k.
  const RigFeaturePoint& feature_point(int k) const { return feature_points_[k]; }
  /// Index of the feature point named `name`, or -1.
  int FindFeaturePoint(const char* name) const;

  /// Expression count E.
  int num_expressions() const { return num_expressions_; }
  /// Expression e.
  const RigExpression& expression(int e) const { return expressions_[e]; }
  /// Contraction vector of expression e [M].
  const float* expression_contractions(int e) const {
    return expression_c_ + static_cast<std::size_t>(e) * num_muscles_;
  }
  /// Index of the expression named `name`, or -1.
  int FindExpression(const char* name) const;

  /// Influence table of muscle i (sorted by vertex); empty for rotation muscles.
  const InfluenceEntry* influence(int i, uint32_t* count) const;
  /// Per-vertex weights of rotation muscle i (sorted by vertex); empty for other kinds.
  const VertexWeight* rotation_weights(int i, uint32_t* count) const;
  /// The group list of muscle i (sorted by vertex), empty without a group. The sequential
  /// deformation mode needs it because it re-evaluates the kernel on moved vertices.
  const VertexWeight* group_weights(int i, uint32_t* count) const;

  /// All influence entries of all muscles (muscle i owns [table_begin, +table_count)).
  uint32_t num_influence_entries() const { return num_influence_; }
  /// Total bytes of the loaded rig in its arena (the figure RigArenaBytes reports).
  std::size_t arena_bytes() const { return arena_bytes_; }

 private:
  friend Status LoadRig(const void* blob, std::size_t size, Arena* arena, const Rig** out);
  Rig() = default;

  const char* name_ = "";
  const char* units_ = "";
  uint32_t num_vertices_ = 0;
  uint32_t num_triangles_ = 0;
  int num_muscles_ = 0;
  int num_feature_points_ = 0;
  int num_expressions_ = 0;
  uint32_t num_influence_ = 0;
  uint32_t num_rotation_ = 0;
  uint32_t num_group_ = 0;
  const float* vertices_ = nullptr;
  const uint32_t* triangles_ = nullptr;
  const RigMuscle* muscles_ = nullptr;
  const RigFeaturePoint* feature_points_ = nullptr;
  const RigExpression* expressions_ = nullptr;
  const float* expression_c_ = nullptr;
  const InfluenceEntry* influence_ = nullptr;
  const VertexWeight* rotation_ = nullptr;
  const VertexWeight* group_ = nullptr;
  std::size_t arena_bytes_ = 0;
};

}  // namespace myoface
