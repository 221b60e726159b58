#include "myoface/runtime/rig_loader.h"

#include "myoface/runtime/muscle_kernels.h"

#include <cmath>
#include <cstring>
#include <new>

#include "crc32.h"
#include "myo_format.h"

namespace myoface {
namespace {

constexpr ErrorPrefix Corrupt{StatusCode::kCorrupt, ".myo"};

// Checked layout of a blob: header and section table, read with memcpy because the
// caller's buffer need not be aligned.
struct Layout {
  myo::Header header;
  myo::SectionEntry sections[myo::kNumSections];
};

Status ReadLayout(const void* blob, std::size_t size, bool check_crc, Layout* out) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
  return Status::Error(StatusCode::kUnavailable, ".myo: big-endian hosts are not supported");
#endif
  if (blob == nullptr) return Status::Error(StatusCode::kInvalidArgument, ".myo: blob is null");
  const auto* bytes = static_cast<const unsigned char*>(blob);
  if (size < myo::kHeaderBytes)
    return Corrupt("header: blob is %zu bytes, a header needs %u", size, myo::kHeaderBytes);
  myo::Header& h = out->header;
  std::memcpy(&h, bytes, sizeof h);
  if (std::memcmp(h.magic, myo::kMagic, 4) != 0)
    return Corrupt("header: magic is %02x %02x %02x %02x, expected \"MYOF\"",
                   static_cast<unsigned char>(h.magic[0]), static_cast<unsigned char>(h.magic[1]),
                   static_cast<unsigned char>(h.magic[2]), static_cast<unsigned char>(h.magic[3]));
  if (h.version != kMyoFormatVersion)
    return Status::Error(StatusCode::kParseError,
                         ".myo: header: version is %u, this runtime reads version %u", h.version,
                         kMyoFormatVersion);
  if (h.total_size != size)
    return Corrupt("header: total_size is %u but the blob is %zu bytes", h.total_size, size);
  if (check_crc) {
    const uint32_t crc = Crc32(bytes + myo::kCrcStart, size - myo::kCrcStart);
    if (crc != h.crc32) return Corrupt("header: CRC32 is %08x, the data gives %08x", h.crc32, crc);
  }
  if (h.header_bytes != myo::kHeaderBytes)
    return Corrupt("header: header_bytes is %u, expected %u", h.header_bytes, myo::kHeaderBytes);
  if (h.section_count != myo::kNumSections)
    return Corrupt("header: section_count is %u, version %u has %u", h.section_count,
                   kMyoFormatVersion, myo::kNumSections);
  if (h.flags != 0 || h.reserved != 0)
    return Corrupt("header: flags/reserved are %u/%u, expected 0", h.flags, h.reserved);
  const std::size_t table_end =
      myo::kHeaderBytes + std::size_t{myo::kNumSections} * myo::kSectionEntryBytes;
  if (size < table_end)
    return Corrupt("section table: blob is %zu bytes, the table ends at %zu", size, table_end);
  std::memcpy(out->sections, bytes + myo::kHeaderBytes, sizeof out->sections);
  uint64_t prev_end = table_end;
  for (uint32_t s = 0; s < myo::kNumSections; ++s) {
    const myo::SectionEntry& e = out->sections[s];
    const uint32_t id = s + 1;
    if (e.id != id)
      return Corrupt("section table: entry %u has id %u, expected %u (%s)", s, e.id, id,
                     myo::kSectionNames[id]);
    const char* name = myo::kSectionNames[id];
    if (e.offset % myo::kSectionAlign != 0)
      return Corrupt("section %s: offset %u is not a multiple of %u", name, e.offset,
                     myo::kSectionAlign);
    if (e.offset < prev_end)
      return Corrupt("section %s: offset %u overlaps what precedes it (ends at %llu)", name,
                     e.offset, static_cast<unsigned long long>(prev_end));
    const uint64_t end = uint64_t{e.offset} + e.size;
    if (end > size)
      return Corrupt("section %s: ends at %llu, past the blob's %zu bytes", name,
                     static_cast<unsigned long long>(end), size);
    if (uint64_t{e.count} * myo::kRecordBytes[id] != e.size)
      return Corrupt("section %s: size %u is not count %u x %u-byte records", name, e.size, e.count,
                     myo::kRecordBytes[id]);
    prev_end = end;
  }
  return Status::Ok();
}

std::size_t ArenaBytesFor(const Layout& l) {
  std::size_t total = Arena::AlignUp(sizeof(Rig), myo::kSectionAlign);
  for (const auto& e : l.sections) total += Arena::AlignUp(e.size, myo::kSectionAlign);
  // One block aligned to 16: up to 15 bytes of padding wherever the arena's free space starts.
  return total + (myo::kSectionAlign - 1);
}

bool Terminated(const char* s, std::size_t cap) { return std::memchr(s, '\0', cap) != nullptr; }
bool Finite(float v) { return std::isfinite(v); }
bool FiniteN(const float* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

// Range [begin, begin+count) inside [0, total), without overflow.
bool InRange(uint32_t begin, uint32_t count, uint32_t total) {
  return begin <= total && count <= total - begin;
}

Status CheckMuscleRecord(const RigMuscle& m, uint32_t i, const Layout& l) {
  const uint32_t nm = l.sections[myo::kMuscles - 1].count;
  if (!Terminated(m.name, sizeof m.name))
    return Corrupt("section muscles: muscle %u: name is not terminated", i);
  const MuscleParams& p = m.params;
  const uint32_t kind = static_cast<uint32_t>(p.kind);
  if (kind > static_cast<uint32_t>(MuscleKind::kRotation))
    return Corrupt("section muscles: muscle %u \"%s\": kind %u unknown", i, m.name, kind);
  // Every float of the parameter block must be finite (the struct is floats after `kind`).
  constexpr int kParamFloats =
      static_cast<int>((sizeof(MuscleParams) - sizeof(MuscleKind)) / sizeof(float));
  float pf[kParamFloats];
  std::memcpy(pf, reinterpret_cast<const unsigned char*>(&p) + sizeof(MuscleKind), sizeof pf);
  if (!FiniteN(pf, kParamFloats))
    return Corrupt("section muscles: muscle %u \"%s\": non-finite parameter", i, m.name);
  if (m.mirror < -1 || m.mirror >= static_cast<int32_t>(nm))
    return Corrupt("section muscles: muscle %u \"%s\": mirror index %d out of range", i, m.name,
                   m.mirror);
  if (m.num_aus > static_cast<uint32_t>(kMaxAusPerMuscle))
    return Corrupt("section muscles: muscle %u \"%s\": %u action units (limit %d)", i, m.name,
                   m.num_aus, kMaxAusPerMuscle);
  if (!InRange(m.group_begin, m.group_count, l.sections[myo::kGroupWeights - 1].count))
    return Corrupt(
        "section muscles: muscle %u \"%s\": group list [%u, +%u) outside group_weights (%u)", i,
        m.name, m.group_begin, m.group_count, l.sections[myo::kGroupWeights - 1].count);
  const bool rot = p.kind == MuscleKind::kRotation;
  const myo::SectionId tid = rot ? myo::kRotationWeights : myo::kInfluence;
  if (!InRange(m.table_begin, m.table_count, l.sections[tid - 1].count))
    return Corrupt("section muscles: muscle %u \"%s\": table [%u, +%u) outside %s (%u)", i, m.name,
                   m.table_begin, m.table_count, myo::kSectionNames[tid],
                   l.sections[tid - 1].count);
  // Kind, range and geometry: the validator's own check (muscle_kernels.h), so the
  // kernels never divide by zero and a rig is refused here exactly when compiling it
  // would have been.
  const Status geometry =
      CheckMuscleParams(p, m.range_lo, m.range_hi, m.group_mode, m.group_count > 0);
  if (!geometry.ok())
    return Corrupt("section muscles: muscle %u \"%s\": %s", i, m.name, geometry.message());
  return Status::Ok();
}

Status CheckVertexWeights(const VertexWeight* w, uint32_t n, uint32_t nv, const char* section) {
  for (uint32_t k = 0; k < n; ++k) {
    if (w[k].vertex >= nv)
      return Corrupt("section %s: entry %u: vertex %u >= %u vertices", section, k, w[k].vertex, nv);
    if (!Finite(w[k].weight))
      return Corrupt("section %s: entry %u: weight is not finite", section, k);
  }
  return Status::Ok();
}

}  // namespace

Status RigArenaBytes(const void* blob, std::size_t size, std::size_t* bytes) {
  *bytes = 0;
  Layout l;
  MYOFACE_RETURN_IF_ERROR(ReadLayout(blob, size, /*check_crc=*/false, &l));
  *bytes = ArenaBytesFor(l);
  return Status::Ok();
}

Status LoadRig(const void* blob, std::size_t size, Arena* arena, const Rig** out) {
  *out = nullptr;
  if (arena == nullptr) return Status::Error(StatusCode::kInvalidArgument, ".myo: arena is null");
  Layout l;
  MYOFACE_RETURN_IF_ERROR(ReadLayout(blob, size, /*check_crc=*/true, &l));
  const auto count = [&](myo::SectionId id) { return l.sections[id - 1].count; };
  const uint32_t nv = count(myo::kVertices), nt = count(myo::kTriangles), nm = count(myo::kMuscles);
  const uint32_t nf = count(myo::kFeaturePoints), ne = count(myo::kExpressions);
  if (count(myo::kInfo) != 1)
    return Corrupt("section info: count %u, expected 1", count(myo::kInfo));
  if (nv == 0 || nv > kMaxRigVertices)
    return Corrupt("section vertices: count %u outside 1..%u", nv, kMaxRigVertices);
  if (nt > kMaxRigTriangles)
    return Corrupt("section triangles: count %u above %u", nt, kMaxRigTriangles);
  if (nm == 0 || nm > static_cast<uint32_t>(kMaxMuscles))
    return Corrupt("section muscles: count %u outside 1..%d", nm, kMaxMuscles);
  if (nf > static_cast<uint32_t>(kMaxLandmarks))
    return Corrupt("section feature_points: count %u above %d", nf, kMaxLandmarks);
  if (ne > static_cast<uint32_t>(kMaxExpressions))
    return Corrupt("section expressions: count %u above %d", ne, kMaxExpressions);
  if (count(myo::kExpressionContractions) != ne * nm)
    return Corrupt(
        "section expression_contractions: count %u, expected %u expressions x %u muscles",
        count(myo::kExpressionContractions), ne, nm);

  // One block: the Rig object, then every section 16-byte aligned. Copy first, check the
  // aligned copy, and give the block back if anything is wrong.
  const std::size_t mark = arena->used();
  std::size_t block_bytes = ArenaBytesFor(l) - (myo::kSectionAlign - 1);
  void* block = nullptr;
  MYOFACE_RETURN_IF_ERROR(arena->Allocate(block_bytes, myo::kSectionAlign, &block));
  auto* base = static_cast<unsigned char*>(block);
  const auto* src = static_cast<const unsigned char*>(blob);
  unsigned char* sec[myo::kNumSections];
  std::size_t at = Arena::AlignUp(sizeof(Rig), myo::kSectionAlign);
  for (uint32_t s = 0; s < myo::kNumSections; ++s) {
    sec[s] = base + at;
    if (l.sections[s].size) std::memcpy(sec[s], src + l.sections[s].offset, l.sections[s].size);
    at += Arena::AlignUp(l.sections[s].size, myo::kSectionAlign);
  }
  const auto fail = [&](Status st) {
    arena->RewindTo(mark);
    return st;
  };

  const auto* info = reinterpret_cast<const myo::RigInfoRecord*>(sec[myo::kInfo - 1]);
  if (!Terminated(info->name, sizeof info->name) || !Terminated(info->units, sizeof info->units))
    return fail(Corrupt("section info: name or units not terminated"));
  const auto* vertices = reinterpret_cast<const float*>(sec[myo::kVertices - 1]);
  for (uint32_t v = 0; v < nv; ++v)
    if (!FiniteN(vertices + 3 * v, 3))
      return fail(Corrupt("section vertices: vertex %u is not finite", v));
  const auto* tris = reinterpret_cast<const uint32_t*>(sec[myo::kTriangles - 1]);
  for (uint32_t t = 0; t < nt * 3; ++t)
    if (tris[t] >= nv)
      return fail(
          Corrupt("section triangles: triangle %u: index %u >= %u vertices", t / 3, tris[t], nv));
  const auto* muscles = reinterpret_cast<const RigMuscle*>(sec[myo::kMuscles - 1]);
  for (uint32_t i = 0; i < nm; ++i) {
    Status st = CheckMuscleRecord(muscles[i], i, l);
    if (!st.ok()) return fail(st);
  }
  const auto* groups = reinterpret_cast<const VertexWeight*>(sec[myo::kGroupWeights - 1]);
  Status st = CheckVertexWeights(groups, count(myo::kGroupWeights), nv, "group_weights");
  if (!st.ok()) return fail(st);
  const auto* rot = reinterpret_cast<const VertexWeight*>(sec[myo::kRotationWeights - 1]);
  st = CheckVertexWeights(rot, count(myo::kRotationWeights), nv, "rotation_weights");
  if (!st.ok()) return fail(st);
  const auto* fps = reinterpret_cast<const RigFeaturePoint*>(sec[myo::kFeaturePoints - 1]);
  for (uint32_t k = 0; k < nf; ++k) {
    const RigFeaturePoint& f = fps[k];
    if (!Terminated(f.name, sizeof f.name) || !Terminated(f.fdp, sizeof f.fdp))
      return fail(Corrupt("section feature_points: point %u: name or fdp not terminated", k));
    if (f.vertex >= nv)
      return fail(Corrupt("section feature_points: point %u \"%s\": vertex %u >= %u", k, f.name,
                          f.vertex, nv));
    if (f.ibug < -1 || f.ibug > 67)
      return fail(Corrupt("section feature_points: point %u \"%s\": ibug %d", k, f.name, f.ibug));
    if (f.rigid > 1)
      return fail(Corrupt("section feature_points: point %u \"%s\": rigid %u", k, f.name, f.rigid));
  }
  const auto* exprs = reinterpret_cast<const RigExpression*>(sec[myo::kExpressions - 1]);
  for (uint32_t e = 0; e < ne; ++e)
    if (!Terminated(exprs[e].name, sizeof exprs[e].name))
      return fail(Corrupt("section expressions: expression %u: name not terminated", e));
  const auto* expr_c = reinterpret_cast<const float*>(sec[myo::kExpressionContractions - 1]);
  if (!FiniteN(expr_c, static_cast<int>(ne * nm)))
    return fail(Corrupt("section expression_contractions: non-finite value"));
  const auto* infl = reinterpret_cast<const InfluenceEntry*>(sec[myo::kInfluence - 1]);
  for (uint32_t k = 0; k < count(myo::kInfluence); ++k) {
    if (infl[k].vertex >= nv)
      return fail(Corrupt("section influence: entry %u: vertex %u >= %u", k, infl[k].vertex, nv));
    if (!FiniteN(infl[k].d, 3))
      return fail(Corrupt("section influence: entry %u: non-finite displacement", k));
  }

  // Per-muscle lists must be strictly increasing by vertex: the solver binding searches them.
  for (uint32_t i = 0; i < nm; ++i) {
    const RigMuscle& m = muscles[i];
    const bool is_rot = m.params.kind == MuscleKind::kRotation;
    for (uint32_t k = 1; k < m.table_count; ++k) {
      const uint32_t a =
          is_rot ? rot[m.table_begin + k - 1].vertex : infl[m.table_begin + k - 1].vertex;
      const uint32_t b = is_rot ? rot[m.table_begin + k].vertex : infl[m.table_begin + k].vertex;
      if (a >= b)
        return fail(
            Corrupt("section %s: muscle %u \"%s\": entry %u: vertex %u after %u (not sorted)",
                    is_rot ? "rotation_weights" : "influence", i, m.name, k, b, a));
    }
    for (uint32_t k = 1; k < m.group_count; ++k)
      if (groups[m.group_begin + k - 1].vertex >= groups[m.group_begin + k].vertex)
        return fail(
            Corrupt("section group_weights: muscle %u \"%s\": entry %u not sorted by vertex", i,
                    m.name, k));
  }

  Rig* rig = new (base) Rig();
  rig->name_ = info->name;
  rig->units_ = info->units;
  rig->num_vertices_ = nv;
  rig->num_triangles_ = nt;
  rig->num_muscles_ = static_cast<int>(nm);
  rig->num_feature_points_ = static_cast<int>(nf);
  rig->num_expressions_ = static_cast<int>(ne);
  rig->num_influence_ = count(myo::kInfluence);
  rig->num_rotation_ = count(myo::kRotationWeights);
  rig->num_group_ = count(myo::kGroupWeights);
  rig->vertices_ = vertices;
  rig->triangles_ = tris;
  rig->muscles_ = muscles;
  rig->feature_points_ = fps;
  rig->expressions_ = exprs;
  rig->expression_c_ = expr_c;
  rig->influence_ = infl;
  rig->rotation_ = rot;
  rig->group_ = groups;
  rig->arena_bytes_ = arena->used() - mark;
  *out = rig;
  return Status::Ok();
}

}  // namespace myoface
