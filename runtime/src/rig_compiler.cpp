#include "myoface/runtime/rig_compiler.h"

#include <algorithm>
#include <cstring>
#include <string>
#include <unordered_map>

#include "crc32.h"
#include "myo_format.h"
#include "myoface/runtime/muscle_kernels.h"
#include "myoface/runtime/rig_loader.h"
#include "myoface/runtime/rig_validate.h"

namespace myoface {
namespace {

void CopyName(char* dst, std::size_t cap, const std::string& s) {
  std::memset(dst, 0, cap);
  std::memcpy(dst, s.data(), std::min(s.size(), cap - 1));
}

// Appends raw records to the blob at the next aligned offset and fills the table entry.
void AppendSection(std::vector<uint8_t>* blob, myo::SectionEntry* entry, uint32_t id,
                   const void* data, std::size_t size, std::size_t count) {
  blob->resize(Arena::AlignUp(blob->size(), myo::kSectionAlign), 0);
  entry->id = id;
  entry->offset = static_cast<uint32_t>(blob->size());
  entry->size = static_cast<uint32_t>(size);
  entry->count = static_cast<uint32_t>(count);
  const auto* p = static_cast<const uint8_t*>(data);
  if (size) blob->insert(blob->end(), p, p + size);
}

template <typename T>
void PutU32(std::vector<uint8_t>* blob, std::size_t at, T v) {
  const uint32_t u = static_cast<uint32_t>(v);
  for (int b = 0; b < 4; ++b) (*blob)[at + b] = static_cast<uint8_t>(u >> (8 * b));
}

}  // namespace

Status CompileRig(const RigSource& rig, std::vector<uint8_t>* out) {
  out->clear();
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
  return Status::Error(StatusCode::kUnavailable, "CompileRig: big-endian hosts are not supported");
#endif
  MYOFACE_RETURN_IF_ERROR(ValidateRigSource(rig));
  const std::size_t nv = rig.vertices.size();
  const std::size_t nm = rig.muscles.size();

  std::unordered_map<std::string, std::size_t> group_index, muscle_index;
  for (std::size_t g = 0; g < rig.groups.size(); ++g) group_index[rig.groups[g].name] = g;
  for (std::size_t i = 0; i < nm; ++i) muscle_index[rig.muscles[i].name] = i;

  myo::RigInfoRecord info;
  CopyName(info.name, sizeof info.name, rig.name);
  CopyName(info.units, sizeof info.units, rig.units);

  std::vector<float> vertices(nv * 3);
  for (std::size_t v = 0; v < nv; ++v)
    for (int a = 0; a < 3; ++a) vertices[v * 3 + a] = rig.vertices[v][a];
  std::vector<uint32_t> triangles;
  triangles.reserve(rig.triangles.size() * 3);
  for (const auto& t : rig.triangles) triangles.insert(triangles.end(), t.begin(), t.end());

  std::vector<RigMuscle> muscles(nm);
  std::vector<VertexWeight> group_weights, rotation_weights;
  std::vector<InfluenceEntry> influence;
  std::vector<float> w(nv);
  for (std::size_t i = 0; i < nm; ++i) {
    const MuscleSource& src = rig.muscles[i];
    RigMuscle& m = muscles[i];
    m = RigMuscle{};
    CopyName(m.name, sizeof m.name, src.name);
    m.params = MuscleParamsFrom(src);
    m.range_lo = src.range_lo;
    m.range_hi = src.range_hi;
    m.mirror = src.mirror_of.empty() ? -1 : static_cast<int32_t>(muscle_index[src.mirror_of]);
    m.num_aus = static_cast<uint32_t>(src.action_units.size());
    for (std::size_t a = 0; a < src.action_units.size(); ++a) m.aus[a] = src.action_units[a];
    // A group named without a mode means "weight" (the JSON default).
    m.group_mode = src.group.empty()                    ? GroupMode::kNone
                   : src.group_mode == GroupMode::kNone ? GroupMode::kWeight
                                                        : src.group_mode;

    // Group list (sorted by vertex) and the per-vertex weight it implies.
    std::vector<VertexWeight> members;
    if (!src.group.empty()) {
      for (const auto& mem : rig.groups[group_index[src.group]].members)
        members.push_back(VertexWeight{mem.first, mem.second});
      std::sort(members.begin(), members.end(),
                [](const VertexWeight& a, const VertexWeight& b) { return a.vertex < b.vertex; });
    }
    m.group_begin = static_cast<uint32_t>(group_weights.size());
    m.group_count = static_cast<uint32_t>(members.size());
    group_weights.insert(group_weights.end(), members.begin(), members.end());
    std::fill(w.begin(), w.end(), m.group_mode == GroupMode::kWeight ? 0.0f : 1.0f);
    for (const auto& mem : members)
      w[mem.vertex] = m.group_mode == GroupMode::kExclude ? 0.0f : mem.weight;

    if (src.kind == MuscleKind::kRotation) {
      m.table_begin = static_cast<uint32_t>(rotation_weights.size());
      for (const auto& mem : members)
        if (mem.weight > 0.0f) rotation_weights.push_back(mem);
      m.table_count = static_cast<uint32_t>(rotation_weights.size()) - m.table_begin;
      continue;
    }
    // The influence table: the kernel at every neutral vertex, times its group weight.
    m.table_begin = static_cast<uint32_t>(influence.size());
    for (std::size_t v = 0; v < nv; ++v) {
      if (w[v] == 0.0f) continue;
      float d[3];
      MuscleDisplacement(m.params, &vertices[v * 3], d);
      if (d[0] == 0.0f && d[1] == 0.0f && d[2] == 0.0f) continue;
      influence.push_back(
          InfluenceEntry{static_cast<uint32_t>(v), {d[0] * w[v], d[1] * w[v], d[2] * w[v]}});
    }
    m.table_count = static_cast<uint32_t>(influence.size()) - m.table_begin;
  }

  std::vector<RigFeaturePoint> fps(rig.feature_points.size());
  for (std::size_t k = 0; k < fps.size(); ++k) {
    const auto& src = rig.feature_points[k];
    std::memset(&fps[k], 0, sizeof fps[k]);
    CopyName(fps[k].name, sizeof fps[k].name, src.name);
    fps[k].vertex = src.vertex;
    fps[k].ibug = src.ibug;
    CopyName(fps[k].fdp, sizeof fps[k].fdp, src.fdp);
    fps[k].rigid = src.rigid ? 1u : 0u;
  }
  std::vector<RigExpression> exprs(rig.expressions.size());
  std::vector<float> expr_c(rig.expressions.size() * nm, 0.0f);
  for (std::size_t e = 0; e < exprs.size(); ++e) {
    CopyName(exprs[e].name, sizeof exprs[e].name, rig.expressions[e].name);
    for (const auto& kv : rig.expressions[e].contractions)
      expr_c[e * nm + muscle_index[kv.first]] = kv.second;
  }

  std::vector<uint8_t>& blob = *out;
  blob.assign(myo::kHeaderBytes + myo::kNumSections * myo::kSectionEntryBytes, 0);
  myo::SectionEntry table[myo::kNumSections];
  AppendSection(&blob, &table[0], myo::kInfo, &info, sizeof info, 1);
  AppendSection(&blob, &table[1], myo::kVertices, vertices.data(), vertices.size() * sizeof(float),
                nv);
  AppendSection(&blob, &table[2], myo::kTriangles, triangles.data(),
                triangles.size() * sizeof(uint32_t), rig.triangles.size());
  AppendSection(&blob, &table[3], myo::kMuscles, muscles.data(), muscles.size() * sizeof(RigMuscle),
                nm);
  AppendSection(&blob, &table[4], myo::kGroupWeights, group_weights.data(),
                group_weights.size() * sizeof(VertexWeight), group_weights.size());
  AppendSection(&blob, &table[5], myo::kFeaturePoints, fps.data(),
                fps.size() * sizeof(RigFeaturePoint), fps.size());
  AppendSection(&blob, &table[6], myo::kExpressions, exprs.data(),
                exprs.size() * sizeof(RigExpression), exprs.size());
  AppendSection(&blob, &table[7], myo::kExpressionContractions, expr_c.data(),
                expr_c.size() * sizeof(float), expr_c.size());
  AppendSection(&blob, &table[8], myo::kInfluence, influence.data(),
                influence.size() * sizeof(InfluenceEntry), influence.size());
  AppendSection(&blob, &table[9], myo::kRotationWeights, rotation_weights.data(),
                rotation_weights.size() * sizeof(VertexWeight), rotation_weights.size());
  blob.resize(Arena::AlignUp(blob.size(), myo::kSectionAlign), 0);
  if (blob.size() > myo::kMaxBlobBytes) {
    std::size_t n = blob.size();
    blob.clear();
    return Status::Error(StatusCode::kOutOfMemory,
                         "CompileRig: blob would be %zu bytes, the limit is %llu", n,
                         static_cast<unsigned long long>(myo::kMaxBlobBytes));
  }
  std::memcpy(blob.data() + myo::kHeaderBytes, table, sizeof table);
  std::memcpy(blob.data(), myo::kMagic, 4);
  PutU32(&blob, 4, kMyoFormatVersion);
  PutU32(&blob, 8, blob.size());
  PutU32(&blob, 16, myo::kHeaderBytes);
  PutU32(&blob, 20, myo::kNumSections);
  PutU32(&blob, 12, Crc32(blob.data() + myo::kCrcStart, blob.size() - myo::kCrcStart));
  return Status::Ok();
}

}  // namespace myoface
