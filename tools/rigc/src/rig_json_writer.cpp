// Rig JSON writer: RigSource -> version-1 rig JSON (+ optional OBJ), the inverse of
// rig_json_reader.cpp. Used by `myoface import-waters` and by the rig generator.
#include <charconv>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "myoface/rigc/obj_mesh.h"
#include "myoface/rigc/rig_json.h"

namespace myoface::rigc {
namespace {

using Json = nlohmann::ordered_json;

// A float as the double with the same shortest decimal text, so the JSON shows "0.1"
// (not 0.10000000149011612) and still reads back to the identical float.
Json Num(float v) { return std::strtod(FloatToText(v).c_str(), nullptr); }

Json Vec(const Vec3f& v) { return Json::array({Num(v[0]), Num(v[1]), Num(v[2])}); }

// Pretty-prints with one line per object member but arrays of plain values on one line
// ([x, y, z], [a, b, c]), so an inline mesh stays one vertex per line.
void Print(const Json& j, int indent, std::string* out) {
  auto pad = [&](int n) { out->append(static_cast<size_t>(n), ' '); };
  if (j.is_object()) {
    if (j.empty()) {
      *out += "{}";
      return;
    }
    *out += "{\n";
    size_t i = 0;
    for (auto it = j.begin(); it != j.end(); ++it, ++i) {
      pad(indent + 2);
      *out += Json(it.key()).dump() + ": ";
      Print(it.value(), indent + 2, out);
      *out += i + 1 < j.size() ? ",\n" : "\n";
    }
    pad(indent);
    *out += "}";
  } else if (j.is_array()) {
    bool flat = true;
    for (const auto& e : j) flat = flat && !e.is_structured();
    if (flat) {
      *out += j.dump(-1, ' ', false);
      return;
    }
    *out += "[\n";
    for (size_t i = 0; i < j.size(); ++i) {
      pad(indent + 2);
      Print(j[i], indent + 2, out);
      *out += i + 1 < j.size() ? ",\n" : "\n";
    }
    pad(indent);
    *out += "]";
  } else {
    *out += j.dump();
  }
}

Json MuscleJson(const MuscleSource& m) {
  Json j;
  j["name"] = m.name;
  j["kind"] = MuscleKindName(m.kind);
  switch (m.kind) {
    case MuscleKind::kLinear:
    case MuscleKind::kGeoface:
      j["attachment"] = Vec(m.attachment);
      j["insertion"] = Vec(m.insertion);
      j["zone_deg"] = Num(m.zone_deg);
      j["fall_start"] = Num(m.fall_start);
      j["fall_end"] = Num(m.fall_end);
      break;
    case MuscleKind::kRadial:
      j["attachment"] = Vec(m.attachment);
      j["insertion"] = Vec(m.insertion);
      j["radius"] = Num(m.radius);
      break;
    case MuscleKind::kSphincter:
      j["center"] = Vec(m.center);
      j["axis_x"] = Vec(m.axis_x);
      j["normal"] = Vec(m.normal);
      j["semi_axes"] = Json::array({Num(m.semi_a), Num(m.semi_b)});
      break;
    case MuscleKind::kRotation:
      j["pivot"] = Vec(m.pivot);
      j["axis"] = Vec(m.axis);
      j["degrees_per_unit"] = Num(m.degrees_per_unit);
      break;
  }
  j["range"] = Json::array({Num(m.range_lo), Num(m.range_hi)});
  j["au"] = m.action_units;
  if (!m.mirror_of.empty()) j["mirror_of"] = m.mirror_of;
  if (!m.group.empty() && m.group_mode != GroupMode::kNone) {
    j["group"] = m.group;
    j["group_mode"] = m.group_mode == GroupMode::kExclude ? "exclude" : "weight";
  }
  return j;
}

}  // namespace

Status WriteRigJson(const RigSource& rig, const std::string& json_path, const RigJsonMesh& mesh) {
  Json doc;
  doc["format"] = "myoface-rig";
  doc["version"] = 1;
  doc["name"] = rig.name;
  if (!rig.units.empty()) doc["units"] = rig.units;
  if (mesh.obj_path.empty()) {
    Json verts = Json::array(), tris = Json::array();
    for (const auto& v : rig.vertices) verts.push_back(Vec(v));
    for (const auto& t : rig.triangles) tris.push_back(Json::array({t[0], t[1], t[2]}));
    doc["mesh"] = {{"vertices", std::move(verts)}, {"triangles", std::move(tris)}};
  } else {
    std::vector<float> xyz;
    xyz.reserve(rig.vertices.size() * 3);
    for (const auto& v : rig.vertices) xyz.insert(xyz.end(), v.begin(), v.end());
    MYOFACE_RETURN_IF_ERROR(WriteObjMesh(mesh.obj_path, xyz.data(), rig.vertices.size(),
                                         rig.triangles, "rig \"" + rig.name + "\" neutral mesh"));
    // Refer to the OBJ relative to the JSON's folder, so the pair can be moved together.
    namespace fs = std::filesystem;
    const fs::path json_dir = fs::absolute(fs::path(json_path)).parent_path();
    const std::string ref = fs::absolute(fs::path(mesh.obj_path))
                                .lexically_normal()
                                .lexically_relative(json_dir)
                                .string();
    doc["mesh"] = {{"obj", ref}};
  }
  if (!rig.groups.empty()) {
    Json groups = Json::object();
    for (const auto& g : rig.groups) {
      Json members = Json::array();
      for (const auto& [v, w] : g.members) members.push_back(Json::array({v, Num(w)}));
      groups[g.name] = std::move(members);
    }
    doc["vertex_groups"] = std::move(groups);
  }
  Json muscles = Json::array();
  for (const auto& m : rig.muscles) muscles.push_back(MuscleJson(m));
  doc["muscles"] = std::move(muscles);
  Json points = Json::array();
  for (const auto& p : rig.feature_points) {
    Json j;
    j["name"] = p.name;
    j["vertex"] = p.vertex;
    if (p.ibug >= 0) j["ibug"] = p.ibug;
    if (!p.fdp.empty()) j["fdp"] = p.fdp;
    if (p.rigid) j["rigid"] = true;
    points.push_back(std::move(j));
  }
  doc["feature_points"] = std::move(points);
  Json expressions = Json::array();
  for (const auto& e : rig.expressions) {
    Json c = Json::object();
    for (const auto& [name, value] : e.contractions) c[name] = Num(value);
    expressions.push_back({{"name", e.name}, {"contractions", std::move(c)}});
  }
  doc["expressions"] = std::move(expressions);

  std::ofstream out(json_path, std::ios::binary | std::ios::trunc);
  if (!out)
    return Status::Error(StatusCode::kIoError, "%s: cannot open for writing", json_path.c_str());
  std::string text;
  Print(doc, 0, &text);
  out << text << "\n";
  out.flush();
  if (!out) return Status::Error(StatusCode::kIoError, "%s: write failed", json_path.c_str());
  return Status::Ok();
}

}  // namespace myoface::rigc
