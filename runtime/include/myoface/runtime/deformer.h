#pragma once
// Deformer: poses a loaded rig. x = x0 + sum_i c_i D_i from the influence tables, then
// each rotation muscle exactly (Rodrigues, per-vertex weighted angle, in rig order).
// Init sizes everything from the rig into an arena; Deform never allocates.
#include <cstddef>
#include <cstdint>

#include "myoface/core/status.h"
#include "myoface/runtime/arena.h"
#include "myoface/runtime/rig.h"

namespace myoface {

/// How Deform computes the non-rotation muscles.
enum class DeformMode {
  /// Precomputed influence tables, summed (the runtime's model; fast).
  kTables,
  /// The original Parke–Waters program: each muscle's kernel evaluated on the vertices
  /// already moved by the muscles before it, in rig order. Slow; for fidelity only.
  kSequential,
  /// The same sum as kTables but every kernel evaluated per frame at the neutral
  /// positions, without tables (the benchmark's baseline). Slow.
  kDirect,
};

/// Deforms one rig into caller-provided vertex (and normal) buffers.
class Deformer {
 public:
  /// Arena bytes Init takes for `rig` at worst over the address the arena's free space
  /// starts at (Arena::MeasureWorstCase over Init itself): one float per vertex, the
  /// rotation plan (each rotation's distinct weights and their matrices) and Init's sort
  /// scratch. Exact: enough wherever the arena starts, one byte fewer fails somewhere.
  static std::size_t ArenaBytes(const Rig& rig);

  /// Binds to `rig` (which must outlive the deformer) and places the scratch it needs in
  /// `arena`. Fails with kOutOfMemory when the arena is too small. Given a measuring arena
  /// (Arena::Measuring) it only makes its allocations and leaves the deformer unbound.
  Status Init(const Rig& rig, Arena* arena);

  /// Selects the mode (kTables after Init).
  void set_mode(DeformMode mode) { mode_ = mode; }
  /// The current mode.
  DeformMode mode() const { return mode_; }

  /// Writes the posed vertices for contractions `c` [num_muscles] into `out_xyz`
  /// [num_vertices*3] and, if `out_normals` is not null, unit area-weighted vertex normals
  /// [num_vertices*3]. Contractions are used as given (not clamped to the range). Fails
  /// (kInvalidArgument) only if not initialised, a pointer is null or a c is non-finite.
  /// Never allocates.
  Status Deform(const float* c, float* out_xyz, float* out_normals = nullptr);

  /// Area-weighted unit vertex normals of positions `xyz` over the rig's triangles
  /// (a vertex on no triangle gets (0,0,0)). Never allocates.
  void ComputeNormals(const float* xyz, float* out_normals) const;

  /// The rig bound by Init, or null.
  const Rig* rig() const { return rig_; }

 private:
  // Four floats, 16-byte aligned: one column of a rotation matrix (the fourth is 0).
  struct alignas(16) Float4 {
    float v[4];
  };

  Status BuildRotationPlan(Arena* arena);
  void ApplyTables(const float* c, float* out) const;
  void ApplyDirect(const float* c, float* out);
  void ApplySequential(const float* c, float* out);
  void ApplyRotations(const float* c, float* out) const;
  void FillGroupWeights(int muscle);

  const Rig* rig_ = nullptr;
  DeformMode mode_ = DeformMode::kTables;
  float* vertex_weight_ = nullptr;  // [V] scratch: group weight of each vertex, one muscle
  // Rotations: a muscle's matrix depends only on its vertex's weight, and groups share a
  // few weights (the default rig's jaw: 220 distinct over 1040 vertices), so Deform builds
  // one matrix per distinct weight (one sin/cos pair), then rotates every vertex of the
  // group by its weight's matrix without a branch. rotation_entries_ keeps the rig's
  // vertex order; weight_index points into the muscle's slice of rotation_distinct_.
  struct RotationEntry {
    uint32_t vertex;
    uint32_t weight_index;
  };
  struct RotationPlan {
    uint32_t entry_begin, entry_count;        // slice of rotation_entries_
    uint32_t distinct_begin, distinct_count;  // slice of rotation_distinct_
  };
  RotationEntry* rotation_entries_ = nullptr;  // [rotation entries]
  float* rotation_distinct_ = nullptr;         // distinct weights of each muscle, ascending
  RotationPlan* rotation_plan_ = nullptr;      // [M]
  Float4* rotation_columns_ = nullptr;         // [3 * most distinct weights of one muscle]
};

}  // namespace myoface
