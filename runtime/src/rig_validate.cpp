#include "myoface/runtime/rig_validate.h"

#include <cmath>
#include <cstring>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "myoface/core/limits.h"
#include "myoface/runtime/muscle_kernels.h"
#include "myoface/runtime/rig.h"

// Host-side check (it runs before compiling, never per frame), so it may use std containers.
namespace myoface {
namespace {

bool Finite3(const Vec3f& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

constexpr ErrorPrefix Bad{StatusCode::kInvalidArgument, "rig"};

Status CheckName(const std::string& name, const char* what, size_t index) {
  if (name.empty()) return Bad("%s %zu: empty name", what, index);
  if (name.size() >= static_cast<size_t>(kMaxNameBytes))
    return Bad("%s %zu \"%.40s...\": name is %zu bytes, the limit is %d", what, index, name.c_str(),
               name.size(), kMaxNameBytes - 1);
  if (name.find('\0') != std::string::npos)
    return Bad("%s %zu: name holds a NUL byte", what, index);
  return Status::Ok();
}

// `group_members`: each vertex group's name and its number of members.
Status CheckMuscle(const MuscleSource& m,
                   const std::unordered_map<std::string, size_t>& group_members,
                   const std::unordered_map<std::string, size_t>& muscles) {
  const char* n = m.name.c_str();
  // Kind, range and geometry: the one check the .myo loader makes too (muscle_kernels.h).
  // The compiled muscle has a group when its group has members (an empty group compiles
  // to none), so that is what "has a group" means here too.
  const auto group = group_members.find(m.group);
  const bool has_group = !m.group.empty() && group != group_members.end() && group->second > 0;
  const Status geometry =
      CheckMuscleParams(MuscleParamsFrom(m), m.range_lo, m.range_hi, m.group_mode, has_group);
  if (!geometry.ok()) {
    if (!m.group.empty() && group != group_members.end() && group->second == 0)
      return Bad("muscle \"%s\": %s; its group \"%s\" has no vertices", n, geometry.message(),
                 m.group.c_str());
    return Bad("muscle \"%s\": %s", n, geometry.message());
  }
  // What only the source form has: action units, names of the twin and of the group.
  if (m.action_units.size() > static_cast<size_t>(kMaxAusPerMuscle))
    return Bad("muscle \"%s\": %zu action units, the limit is %d", n, m.action_units.size(),
               kMaxAusPerMuscle);
  for (size_t a = 0; a < m.action_units.size(); ++a) {
    if (m.action_units[a] < 1 || m.action_units[a] > 99)
      return Bad("muscle \"%s\": au[%zu] = %d is not a FACS action unit (1..99)", n, a,
                 m.action_units[a]);
    for (size_t b = 0; b < a; ++b)
      if (m.action_units[b] == m.action_units[a])
        return Bad("muscle \"%s\": au %d listed twice", n, m.action_units[a]);
  }
  if (!m.mirror_of.empty()) {
    if (muscles.find(m.mirror_of) == muscles.end())
      return Bad("muscle \"%s\": mirror_of = \"%s\" names no muscle", n, m.mirror_of.c_str());
    if (m.mirror_of == m.name) return Bad("muscle \"%s\": mirror_of names the muscle itself", n);
  }
  if (!m.group.empty() && group == group_members.end())
    return Bad("muscle \"%s\": group = \"%s\" names no vertex group", n, m.group.c_str());
  if (m.group.empty() && m.group_mode != GroupMode::kNone)
    return Bad("muscle \"%s\": group_mode is set but group is empty", n);
  return Status::Ok();
}

}  // namespace

Status ValidateRigSource(const RigSource& rig) {
  if (rig.name.size() >= static_cast<size_t>(kMaxNameBytes))
    return Bad("name is %zu bytes, the limit is %d", rig.name.size(), kMaxNameBytes - 1);
  if (rig.units.size() >= static_cast<size_t>(kMaxUnitsBytes))
    return Bad("units = \"%.20s\" is %zu bytes, the limit is %d", rig.units.c_str(),
               rig.units.size(), kMaxUnitsBytes - 1);
  const size_t nv = rig.vertices.size();
  if (nv == 0) return Bad("the mesh has no vertices");
  if (nv > kMaxRigVertices) return Bad("%zu vertices, the limit is %u", nv, kMaxRigVertices);
  if (rig.triangles.size() > kMaxRigTriangles)
    return Bad("%zu triangles, the limit is %u", rig.triangles.size(), kMaxRigTriangles);
  if (rig.muscles.empty()) return Bad("no muscles");
  if (rig.muscles.size() > static_cast<size_t>(kMaxMuscles))
    return Bad("%zu muscles, the limit is %d (kMaxMuscles)", rig.muscles.size(), kMaxMuscles);
  if (rig.feature_points.size() > static_cast<size_t>(kMaxLandmarks))
    return Bad("%zu feature points, the limit is %d (kMaxLandmarks)", rig.feature_points.size(),
               kMaxLandmarks);
  if (rig.expressions.size() > static_cast<size_t>(kMaxExpressions))
    return Bad("%zu expressions, the limit is %d (kMaxExpressions)", rig.expressions.size(),
               kMaxExpressions);
  if (rig.groups.size() > static_cast<size_t>(kMaxVertexGroups))
    return Bad("%zu vertex groups, the limit is %d", rig.groups.size(), kMaxVertexGroups);

  for (size_t i = 0; i < nv; ++i)
    if (!Finite3(rig.vertices[i]))
      return Bad("vertex %zu = (%g, %g, %g) is not finite", i, rig.vertices[i][0],
                 rig.vertices[i][1], rig.vertices[i][2]);
  for (size_t t = 0; t < rig.triangles.size(); ++t) {
    const auto& tri = rig.triangles[t];
    for (int k = 0; k < 3; ++k)
      if (tri[k] >= nv)
        return Bad("triangle %zu: vertex index %u out of range (%zu vertices)", t, tri[k], nv);
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2])
      return Bad("triangle %zu: repeated vertex index (%u, %u, %u)", t, tri[0], tri[1], tri[2]);
  }
  {
    // The same three vertices twice (in any order or winding) double-count in the normals
    // and usually mean a mirroring or welding bug in whatever made the mesh.
    std::unordered_map<uint64_t, size_t> first;  // key of the sorted triple -> triangle
    first.reserve(rig.triangles.size());
    for (size_t t = 0; t < rig.triangles.size(); ++t) {
      uint32_t a = rig.triangles[t][0], b = rig.triangles[t][1], c = rig.triangles[t][2];
      if (a > b) std::swap(a, b);
      if (b > c) std::swap(b, c);
      if (a > b) std::swap(a, b);
      // Vertex indices are < 2^20 here (checked above), so three fit in 60 bits.
      const uint64_t key = (uint64_t{a} << 40) | (uint64_t{b} << 20) | uint64_t{c};
      auto ins = first.emplace(key, t);
      if (!ins.second)
        return Bad("triangle %zu: same vertices (%u, %u, %u) as triangle %zu", t,
                   rig.triangles[t][0], rig.triangles[t][1], rig.triangles[t][2],
                   ins.first->second);
    }
  }

  std::unordered_map<std::string, size_t> group_members;
  for (size_t g = 0; g < rig.groups.size(); ++g) {
    const auto& grp = rig.groups[g];
    MYOFACE_RETURN_IF_ERROR(CheckName(grp.name, "vertex group", g));
    if (!group_members.emplace(grp.name, grp.members.size()).second)
      return Bad("vertex group \"%s\": duplicate name", grp.name.c_str());
    std::unordered_set<uint32_t> seen;
    for (size_t k = 0; k < grp.members.size(); ++k) {
      const auto& mem = grp.members[k];
      if (mem.first >= nv)
        return Bad("vertex group \"%s\": member %zu: vertex %u out of range (%zu vertices)",
                   grp.name.c_str(), k, mem.first, nv);
      if (!std::isfinite(mem.second) || mem.second < 0.0f || mem.second > 1.0f)
        return Bad("vertex group \"%s\": vertex %u: weight %g outside 0..1", grp.name.c_str(),
                   mem.first, mem.second);
      if (!seen.insert(mem.first).second)
        return Bad("vertex group \"%s\": vertex %u listed twice", grp.name.c_str(), mem.first);
    }
  }

  std::unordered_map<std::string, size_t> muscles;
  for (size_t i = 0; i < rig.muscles.size(); ++i) {
    MYOFACE_RETURN_IF_ERROR(CheckName(rig.muscles[i].name, "muscle", i));
    if (!muscles.emplace(rig.muscles[i].name, i).second)
      return Bad("muscle \"%s\": duplicate name", rig.muscles[i].name.c_str());
  }
  for (const auto& m : rig.muscles) MYOFACE_RETURN_IF_ERROR(CheckMuscle(m, group_members, muscles));

  std::unordered_set<std::string> fp_names;
  std::unordered_set<int> ibugs;
  for (size_t k = 0; k < rig.feature_points.size(); ++k) {
    const auto& fp = rig.feature_points[k];
    MYOFACE_RETURN_IF_ERROR(CheckName(fp.name, "feature point", k));
    if (!fp_names.insert(fp.name).second)
      return Bad("feature point \"%s\": duplicate name", fp.name.c_str());
    if (fp.vertex >= nv)
      return Bad("feature point \"%s\": vertex = %u out of range (%zu vertices)", fp.name.c_str(),
                 fp.vertex, nv);
    if (fp.ibug < -1 || fp.ibug > 67)
      return Bad("feature point \"%s\": ibug = %d is not -1 or 0..67", fp.name.c_str(), fp.ibug);
    if (fp.ibug >= 0 && !ibugs.insert(fp.ibug).second)
      return Bad("feature point \"%s\": ibug = %d is used by another feature point",
                 fp.name.c_str(), fp.ibug);
    if (fp.fdp.size() >= static_cast<size_t>(kMaxFdpBytes))
      return Bad("feature point \"%s\": fdp = \"%.16s\" is longer than %d bytes", fp.name.c_str(),
                 fp.fdp.c_str(), kMaxFdpBytes - 1);
  }

  std::unordered_set<std::string> ex_names;
  for (size_t e = 0; e < rig.expressions.size(); ++e) {
    const auto& ex = rig.expressions[e];
    MYOFACE_RETURN_IF_ERROR(CheckName(ex.name, "expression", e));
    if (!ex_names.insert(ex.name).second)
      return Bad("expression \"%s\": duplicate name", ex.name.c_str());
    std::unordered_set<std::string> named;
    for (const auto& kv : ex.contractions) {
      auto it = muscles.find(kv.first);
      if (it == muscles.end())
        return Bad("expression \"%s\": muscle \"%s\" does not exist", ex.name.c_str(),
                   kv.first.c_str());
      if (!named.insert(kv.first).second)
        return Bad("expression \"%s\": muscle \"%s\" given twice", ex.name.c_str(),
                   kv.first.c_str());
      const MuscleSource& m = rig.muscles[it->second];
      if (!std::isfinite(kv.second) || kv.second < m.range_lo || kv.second > m.range_hi)
        return Bad("expression \"%s\": muscle \"%s\" = %g outside its range [%g, %g]",
                   ex.name.c_str(), kv.first.c_str(), kv.second, m.range_lo, m.range_hi);
    }
  }
  return Status::Ok();
}

}  // namespace myoface
