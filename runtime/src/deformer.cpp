#include "myoface/runtime/deformer.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "myoface/core/math_constants.h"
#include "myoface/core/rotation.h"
#include "myoface/runtime/muscle_kernels.h"

namespace myoface {
namespace {

// Four floats in one SIMD register (SSE on x86-64, NEON on ARM; plain code elsewhere).
// Lane-wise arithmetic in the same order as the scalar code, so results do not change.
typedef float V4 __attribute__((vector_size(16)));

// Unit rotation axis of a muscle (the loader guaranteed it is non-zero).
void UnitAxis(const MuscleParams& p, float k[3]) {
  const float n = std::sqrt(p.axis[0] * p.axis[0] + p.axis[1] * p.axis[1] + p.axis[2] * p.axis[2]);
  k[0] = p.axis[0] / n;
  k[1] = p.axis[1] / n;
  k[2] = p.axis[2] / n;
}

// Sizes of the rotation plan. A muscle's distinct weights are at most the runs of equal
// weights in its (vertex-ordered) list, which bounds them without sorting anything.
struct RotationSizes {
  uint32_t entries = 0;       // all rotation entries
  uint32_t runs = 0;          // sum over muscles of their runs
  uint32_t most_runs = 0;     // of one muscle
  uint32_t most_entries = 0;  // of one muscle
};

RotationSizes CountRotations(const Rig& rig) {
  RotationSizes z;
  for (int i = 0; i < rig.num_muscles(); ++i) {
    uint32_t n = 0;
    const VertexWeight* w = rig.rotation_weights(i, &n);
    uint32_t runs = 0;
    for (uint32_t j = 0; j < n; ++j) runs += (j == 0 || w[j].weight != w[j - 1].weight) ? 1 : 0;
    z.entries += n;
    z.runs += runs;
    z.most_runs = std::max(z.most_runs, runs);
    z.most_entries = std::max(z.most_entries, n);
  }
  return z;
}

V4 Load(const float* f) {  // four floats, 16-byte aligned
  V4 v;
  std::memcpy(&v, f, sizeof v);
  return v;
}

}  // namespace

std::size_t Deformer::ArenaBytes(const Rig& rig) {
  // Init itself, against measuring arenas: the figure is what Init allocates, by construction.
  return Arena::MeasureWorstCase([&rig](Arena* arena) { return Deformer().Init(rig, arena); });
}

Status Deformer::Init(const Rig& rig, Arena* arena) {
  rig_ = nullptr;
  mode_ = DeformMode::kTables;
  if (arena == nullptr)
    return Status::Error(StatusCode::kInvalidArgument, "Deformer: arena is null");
  rig_ = &rig;
  const std::size_t mark = arena->used();
  Status st = arena->AllocateArray<float>(rig.num_vertices(), &vertex_weight_);
  if (st.ok()) st = BuildRotationPlan(arena);
  if (!st.ok()) {
    rig_ = nullptr;
    arena->RewindTo(mark);  // leave the arena as it was
  } else if (arena->measuring()) {
    // Sized; the allocations stay counted (as a real Init's stay placed), so whatever is
    // measured next in the same arena starts where this deformer ends. Nothing is bound.
    rig_ = nullptr;
  }
  return st;
}

Status Deformer::BuildRotationPlan(Arena* arena) {
  const int nm = rig_->num_muscles();
  const RotationSizes z = CountRotations(*rig_);
  MYOFACE_RETURN_IF_ERROR(arena->AllocateArray<RotationEntry>(z.entries, &rotation_entries_));
  MYOFACE_RETURN_IF_ERROR(arena->AllocateArray<float>(z.runs, &rotation_distinct_));
  MYOFACE_RETURN_IF_ERROR(
      arena->AllocateArray<RotationPlan>(static_cast<std::size_t>(nm), &rotation_plan_));
  MYOFACE_RETURN_IF_ERROR(
      arena->AllocateArray<Float4>(std::size_t{3} * z.most_runs, &rotation_columns_));
  // Sort scratch, given back to the arena at the end (ArenaBytes measures the peak, so it
  // counts it).
  const std::size_t mark = arena->used();
  float* sorted = nullptr;
  MYOFACE_RETURN_IF_ERROR(arena->AllocateArray<float>(z.most_entries, &sorted));
  if (arena->measuring()) {  // every allocation is made; the pointers are null
    arena->RewindTo(mark);
    return Status::Ok();
  }
  uint32_t entry = 0, distinct = 0;
  for (int i = 0; i < nm; ++i) {
    uint32_t n = 0;
    const VertexWeight* w = rig_->rotation_weights(i, &n);
    for (uint32_t j = 0; j < n; ++j) sorted[j] = w[j].weight;
    std::sort(sorted, sorted + n);
    float* d = rotation_distinct_ + distinct;
    const uint32_t u = static_cast<uint32_t>(std::unique(sorted, sorted + n) - sorted);
    std::copy(sorted, sorted + u, d);
    rotation_plan_[i] = RotationPlan{entry, n, distinct, u};
    for (uint32_t j = 0; j < n; ++j)
      rotation_entries_[entry + j] = RotationEntry{
          w[j].vertex, static_cast<uint32_t>(std::lower_bound(d, d + u, w[j].weight) - d)};
    entry += n;
    distinct += u;
  }
  arena->RewindTo(mark);
  return Status::Ok();
}

Status Deformer::Deform(const float* c, float* out_xyz, float* out_normals) {
  if (rig_ == nullptr)
    return Status::Error(StatusCode::kInvalidArgument, "Deformer: not initialised");
  if (c == nullptr || out_xyz == nullptr)
    return Status::Error(StatusCode::kInvalidArgument,
                         "Deformer: null contraction or output pointer");
  const int nm = rig_->num_muscles();
  for (int i = 0; i < nm; ++i)
    if (!std::isfinite(c[i]))
      return Status::Error(StatusCode::kInvalidArgument,
                           "Deformer: contraction %d (%s) = %g is not finite", i,
                           rig_->muscle(i).name, static_cast<double>(c[i]));
  std::memcpy(out_xyz, rig_->neutral_xyz(), std::size_t{rig_->num_vertices()} * 3 * sizeof(float));
  switch (mode_) {
    case DeformMode::kTables:
      ApplyTables(c, out_xyz);
      break;
    case DeformMode::kSequential:
      ApplySequential(c, out_xyz);
      break;
    case DeformMode::kDirect:
      ApplyDirect(c, out_xyz);
      break;
  }
  ApplyRotations(c, out_xyz);
  if (out_normals) ComputeNormals(out_xyz, out_normals);
  return Status::Ok();
}

void Deformer::ApplyTables(const float* c, float* out) const {
  // Per muscle, per entry, three scalar read-modify-writes of out[]: measured against a
  // vertex-major gather (sum per vertex in a register, store once) and four-float SIMD
  // forms of both, this plain loop was as fast or faster on the default rig.
  const int nm = rig_->num_muscles();
  for (int i = 0; i < nm; ++i) {
    const float ci = c[i];
    if (ci == 0.0f) continue;  // most muscles rest most of the time
    uint32_t n = 0;
    const InfluenceEntry* e = rig_->influence(i, &n);
    for (uint32_t k = 0; k < n; ++k) {
      float* p = out + 3 * std::size_t{e[k].vertex};
      p[0] += ci * e[k].d[0];
      p[1] += ci * e[k].d[1];
      p[2] += ci * e[k].d[2];
    }
  }
}

void Deformer::FillGroupWeights(int i) {
  const RigMuscle& m = rig_->muscle(i);
  const uint32_t nv = rig_->num_vertices();
  const float fill = m.group_mode == GroupMode::kWeight ? 0.0f : 1.0f;
  for (uint32_t v = 0; v < nv; ++v) vertex_weight_[v] = fill;
  uint32_t n = 0;
  const VertexWeight* g = rig_->group_weights(i, &n);
  for (uint32_t k = 0; k < n; ++k)
    vertex_weight_[g[k].vertex] = m.group_mode == GroupMode::kExclude ? 0.0f : g[k].weight;
}

// The sum of kTables, but every kernel evaluated now, at the neutral positions.
void Deformer::ApplyDirect(const float* c, float* out) {
  const int nm = rig_->num_muscles();
  const uint32_t nv = rig_->num_vertices();
  const float* x0 = rig_->neutral_xyz();
  for (int i = 0; i < nm; ++i) {
    const RigMuscle& m = rig_->muscle(i);
    if (m.params.kind == MuscleKind::kRotation || c[i] == 0.0f) continue;
    FillGroupWeights(i);
    for (uint32_t v = 0; v < nv; ++v) {
      const float w = vertex_weight_[v] * c[i];
      if (w == 0.0f) continue;
      float d[3];
      MuscleDisplacement(m.params, x0 + 3 * std::size_t{v}, d);
      out[3 * v + 0] += w * d[0];
      out[3 * v + 1] += w * d[1];
      out[3 * v + 2] += w * d[2];
    }
  }
}

// The original program: each muscle moves the vertices the previous ones already moved.
void Deformer::ApplySequential(const float* c, float* out) {
  const int nm = rig_->num_muscles();
  const uint32_t nv = rig_->num_vertices();
  for (int i = 0; i < nm; ++i) {
    const RigMuscle& m = rig_->muscle(i);
    if (m.params.kind == MuscleKind::kRotation || c[i] == 0.0f) continue;
    FillGroupWeights(i);
    for (uint32_t v = 0; v < nv; ++v) {
      const float w = vertex_weight_[v] * c[i];
      if (w == 0.0f) continue;
      float* p = out + 3 * std::size_t{v};
      float d[3];
      MuscleDisplacement(m.params, p, d);
      p[0] += w * d[0];
      p[1] += w * d[1];
      p[2] += w * d[2];
    }
  }
}

void Deformer::ApplyRotations(const float* c, float* out) const {
  const int nm = rig_->num_muscles();
  for (int i = 0; i < nm; ++i) {
    const RigMuscle& m = rig_->muscle(i);
    if (m.params.kind != MuscleKind::kRotation || c[i] == 0.0f) continue;
    float k[3];
    UnitAxis(m.params, k);
    const float angle = c[i] * m.params.degrees_per_unit * kDegToRadF;
    const RotationPlan& plan = rotation_plan_[i];
    // Rodrigues (core/rotation.h, the solver binding's matrix too), stored by columns
    // for the four-float product below.
    const float* weights = rotation_distinct_ + plan.distinct_begin;
    for (uint32_t u = 0; u < plan.distinct_count; ++u) {
      float r[9];
      RotationMatrix(k, angle * weights[u], r);
      for (int b = 0; b < 3; ++b) {
        float* col = rotation_columns_[3 * u + b].v;
        col[0] = r[b];
        col[1] = r[3 + b];
        col[2] = r[6 + b];
        col[3] = 0.0f;
      }
    }
    const float* pv = m.params.pivot;
    const V4 pivot = {pv[0], pv[1], pv[2], 0.0f};
    const RotationEntry* entries = rotation_entries_ + plan.entry_begin;
    const Float4* columns = rotation_columns_;
    for (uint32_t j = 0; j < plan.entry_count; ++j) {
      const Float4* R = columns + 3 * std::size_t{entries[j].weight_index};
      float* p = out + 3 * std::size_t{entries[j].vertex};
      const float x = p[0] - pv[0], y = p[1] - pv[1], z = p[2] - pv[2];
      const V4 q = pivot + Load(R[0].v) * x + Load(R[1].v) * y + Load(R[2].v) * z;
      p[0] = q[0];
      p[1] = q[1];
      p[2] = q[2];
    }
  }
}

void Deformer::ComputeNormals(const float* xyz, float* out_normals) const {
  if (rig_ == nullptr || xyz == nullptr || out_normals == nullptr) return;
  const uint32_t nv = rig_->num_vertices(), nt = rig_->num_triangles();
  std::memset(out_normals, 0, std::size_t{nv} * 3 * sizeof(float));
  const uint32_t* tri = rig_->triangles();
  for (uint32_t t = 0; t < nt; ++t) {
    const uint32_t a = tri[3 * t], b = tri[3 * t + 1], cc = tri[3 * t + 2];
    const float* pa = xyz + 3 * std::size_t{a};
    const float* pb = xyz + 3 * std::size_t{b};
    const float* pc = xyz + 3 * std::size_t{cc};
    const float e1[3] = {pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]};
    const float e2[3] = {pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]};
    // The unnormalised cross product is twice the area: area weighting for free.
    const float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                        e1[0] * e2[1] - e1[1] * e2[0]};
    for (const uint32_t v : {a, b, cc})
      for (int k = 0; k < 3; ++k) out_normals[3 * std::size_t{v} + k] += n[k];
  }
  for (uint32_t v = 0; v < nv; ++v) {
    float* n = out_normals + 3 * std::size_t{v};
    const float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (len > 0.0f) {
      n[0] /= len;
      n[1] /= len;
      n[2] /= len;
    }
  }
}

}  // namespace myoface
