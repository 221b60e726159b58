#include "myoface/runtime/deformer.h"

#include <cmath>
#include <cstring>

#include "myoface/runtime/muscle_kernels.h"

namespace myoface {
namespace {

constexpr float kDegToRad = 0.01745329251994329577f;

// Unit rotation axis of a muscle (the loader guaranteed it is non-zero).
void UnitAxis(const MuscleParams& p, float k[3]) {
  const float n = std::sqrt(p.axis[0] * p.axis[0] + p.axis[1] * p.axis[1] + p.axis[2] * p.axis[2]);
  k[0] = p.axis[0] / n;
  k[1] = p.axis[1] / n;
  k[2] = p.axis[2] / n;
}

}  // namespace

std::size_t Deformer::ArenaBytes(const Rig& rig) {
  return Arena::AlignUp(std::size_t{rig.num_vertices()} * sizeof(float), 16) + alignof(float);
}

Status Deformer::Init(const Rig& rig, Arena* arena) {
  rig_ = nullptr;
  mode_ = DeformMode::kTables;
  if (arena == nullptr) return Status::Error(StatusCode::kInvalidArgument, "Deformer: arena is null");
  MYOFACE_RETURN_IF_ERROR(arena->AllocateArray<float>(rig.num_vertices(), &vertex_weight_));
  rig_ = &rig;
  return Status::Ok();
}

Status Deformer::Deform(const float* c, float* out_xyz, float* out_normals) {
  if (rig_ == nullptr) return Status::Error(StatusCode::kInvalidArgument, "Deformer: not initialised");
  if (c == nullptr || out_xyz == nullptr)
    return Status::Error(StatusCode::kInvalidArgument, "Deformer: null contraction or output pointer");
  const int nm = rig_->num_muscles();
  for (int i = 0; i < nm; ++i)
    if (!std::isfinite(c[i]))
      return Status::Error(StatusCode::kInvalidArgument, "Deformer: contraction %d (%s) = %g is not finite", i,
                           rig_->muscle(i).name, static_cast<double>(c[i]));
  std::memcpy(out_xyz, rig_->neutral_xyz(), std::size_t{rig_->num_vertices()} * 3 * sizeof(float));
  switch (mode_) {
    case DeformMode::kTables: ApplyTables(c, out_xyz); break;
    case DeformMode::kSequential: ApplySequential(c, out_xyz); break;
    case DeformMode::kDirect: ApplyDirect(c, out_xyz); break;
  }
  ApplyRotations(c, out_xyz);
  if (out_normals) ComputeNormals(out_xyz, out_normals);
  return Status::Ok();
}

void Deformer::ApplyTables(const float* c, float* out) const {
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
    const float angle = c[i] * m.params.degrees_per_unit * kDegToRad;
    uint32_t n = 0;
    const VertexWeight* w = rig_->rotation_weights(i, &n);
    // Rodrigues as a matrix, rebuilt only when the weight changes: jaw and eyelid groups are
    // mostly weight 1 with a short ramp, so the trig and the matrix are paid a few times.
    const float* pv = m.params.pivot;
    float last_w = 0.0f;
    float R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    for (uint32_t j = 0; j < n; ++j) {
      if (w[j].weight != last_w) {
        last_w = w[j].weight;
        const float t = angle * last_w, c = std::cos(t), s = std::sin(t), v = 1.0f - c;
        R[0] = c + k[0] * k[0] * v;
        R[1] = k[0] * k[1] * v - k[2] * s;
        R[2] = k[0] * k[2] * v + k[1] * s;
        R[3] = k[1] * k[0] * v + k[2] * s;
        R[4] = c + k[1] * k[1] * v;
        R[5] = k[1] * k[2] * v - k[0] * s;
        R[6] = k[2] * k[0] * v - k[1] * s;
        R[7] = k[2] * k[1] * v + k[0] * s;
        R[8] = c + k[2] * k[2] * v;
      }
      float* p = out + 3 * std::size_t{w[j].vertex};
      const float x = p[0] - pv[0], y = p[1] - pv[1], z = p[2] - pv[2];
      p[0] = pv[0] + R[0] * x + R[1] * y + R[2] * z;
      p[1] = pv[1] + R[3] * x + R[4] * y + R[5] * z;
      p[2] = pv[2] + R[6] * x + R[7] * y + R[8] * z;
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
    const float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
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
