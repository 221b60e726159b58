// Rig JSON reader: JSON text -> RigSource, with messages that name file, JSON pointer
// and value. nlohmann-json's exceptions stay inside this file; callers get a Status.
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "myoface/core/limits.h"
#include "myoface/rigc/obj_mesh.h"
#include "myoface/rigc/rig_file.h"
#include "myoface/rigc/rig_json.h"
#include "myoface/runtime/rig.h"
#include "myoface/runtime/rig_validate.h"
#include "myoface/runtime/whole_file.h"

namespace myoface::rigc {
namespace {

// ordered_json keeps the file's key order, so expressions list their muscles in the order
// the author wrote them and errors are reported in reading order.
using Json = nlohmann::ordered_json;

constexpr int kMaxFeaturePoints = 128;  // docs/model-format.md: 0..128 feature points

// "string \"abc\"", "number 3.5", "array of 2", ...: what was found, for messages.
std::string Describe(const Json& j) {
  std::string text;
  switch (j.type()) {
    case Json::value_t::array:
      return "an array of " + std::to_string(j.size());
    case Json::value_t::object:
      return "an object";
    case Json::value_t::null:
      return "null";
    default:
      text = j.dump();
      break;
  }
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return std::string(j.type_name()) + " " + text;
}

// Escapes one JSON pointer token (RFC 6901: '~' -> "~0", '/' -> "~1").
std::string PointerToken(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

std::string Child(const std::string& ptr, const std::string& key) {
  return ptr + "/" + PointerToken(key);
}
std::string Child(const std::string& ptr, size_t index) {
  return ptr + "/" + std::to_string(index);
}

class Reader {
 public:
  Reader(std::string origin, std::vector<std::string>* files_read)
      : origin_(std::move(origin)), files_read_(files_read) {}

  // An error "<file>: <pointer>: <what>". The pointer of the whole document is "/".
  Status Fail(const std::string& ptr, const char* fmt, ...) const
#if defined(__GNUC__)
      __attribute__((format(printf, 3, 4)))
#endif
  {
    const std::string where = origin_ + ": " + (ptr.empty() ? "/" : ptr);
    va_list args;
    va_start(args, fmt);
    Status s = Status::ErrorV(StatusCode::kParseError, where.c_str(), fmt, args);
    va_end(args);
    return s;
  }

  // Rejects keys the schema does not define, so a typo ("fall_strat") is an error
  // rather than a silently defaulted field. Keys starting with '_' are comments.
  Status CheckKeys(const Json& obj, const std::string& ptr,
                   std::initializer_list<const char*> allowed,
                   const char* context = nullptr) const {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      const std::string& key = it.key();
      if (!key.empty() && key[0] == '_') continue;
      bool known = false;
      for (const char* a : allowed) known = known || key == a;
      if (!known)
        return Fail(Child(ptr, key), "unknown field \"%s\"%s%s", key.c_str(), context ? " " : "",
                    context ? context : "");
    }
    return Status::Ok();
  }

  // Finds obj[key]; *found = false when absent. Required fields that are absent fail.
  Status Find(const Json& obj, const std::string& ptr, const char* key, bool required,
              const Json** found) const {
    auto it = obj.find(key);
    if (it == obj.end()) {
      *found = nullptr;
      if (required) return Fail(Child(ptr, key), "missing required field \"%s\"", key);
      return Status::Ok();
    }
    *found = &*it;
    return Status::Ok();
  }

  Status Number(const Json& j, const std::string& ptr, float* out) const {
    if (!j.is_number()) return Fail(ptr, "expected a number, got %s", Describe(j).c_str());
    double v = j.get<double>();
    if (!std::isfinite(v) || std::fabs(v) > std::numeric_limits<float>::max())
      return Fail(ptr, "number %s is out of float range", j.dump().c_str());
    *out = static_cast<float>(v);
    return Status::Ok();
  }

  Status Integer(const Json& j, const std::string& ptr, long long lo, long long hi,
                 long long* out) const {
    if (!j.is_number_integer())
      return Fail(ptr, "expected an integer, got %s", Describe(j).c_str());
    // Unsigned values above LLONG_MAX are out of every range we accept.
    if (j.is_number_unsigned() && j.get<unsigned long long>() > static_cast<unsigned long long>(hi))
      return Fail(ptr, "value %s out of range %lld..%lld", j.dump().c_str(), lo, hi);
    long long v = j.get<long long>();
    if (v < lo || v > hi) return Fail(ptr, "value %lld out of range %lld..%lld", v, lo, hi);
    *out = v;
    return Status::Ok();
  }

  Status String(const Json& j, const std::string& ptr, std::string* out,
                bool is_name = false) const {
    if (!j.is_string()) return Fail(ptr, "expected a string, got %s", Describe(j).c_str());
    *out = j.get<std::string>();
    if (is_name) {
      if (out->empty()) return Fail(ptr, "name is empty");
      if (out->size() >= static_cast<size_t>(kMaxNameBytes))
        return Fail(ptr, "name \"%.60s\" is %zu bytes, limit is %d (kMaxNameBytes - 1)",
                    out->c_str(), out->size(), kMaxNameBytes - 1);
    }
    return Status::Ok();
  }

  Status Vec3(const Json& j, const std::string& ptr, Vec3f* out) const {
    if (!j.is_array() || j.size() != 3)
      return Fail(ptr, "expected [x, y, z], got %s", Describe(j).c_str());
    for (size_t k = 0; k < 3; ++k) MYOFACE_RETURN_IF_ERROR(Number(j[k], Child(ptr, k), &(*out)[k]));
    return Status::Ok();
  }

  Status Array(const Json& j, const std::string& ptr, size_t max_size) const {
    if (!j.is_array()) return Fail(ptr, "expected an array, got %s", Describe(j).c_str());
    if (j.size() > max_size) return Fail(ptr, "has %zu entries, limit is %zu", j.size(), max_size);
    return Status::Ok();
  }

  Status Object(const Json& j, const std::string& ptr) const {
    if (!j.is_object()) return Fail(ptr, "expected an object, got %s", Describe(j).c_str());
    return Status::Ok();
  }

  const std::string& origin() const { return origin_; }
  void NoteFileRead(const std::string& path) const {
    if (files_read_) files_read_->push_back(path);
  }

 private:
  std::string origin_;
  std::vector<std::string>* files_read_;
};

std::string FolderOf(const std::string& path) {
  size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

Status ReadMesh(const Reader& r, const Json& mesh, const std::string& ptr, RigSource* out) {
  MYOFACE_RETURN_IF_ERROR(r.Object(mesh, ptr));
  const Json* obj = nullptr;
  MYOFACE_RETURN_IF_ERROR(r.Find(mesh, ptr, "obj", false, &obj));
  if (obj) {
    MYOFACE_RETURN_IF_ERROR(r.CheckKeys(mesh, ptr, {"obj"},
                                        "(a mesh is either {\"obj\"} or "
                                        "{\"vertices\", \"triangles\"})"));
    std::string file;
    MYOFACE_RETURN_IF_ERROR(r.String(*obj, Child(ptr, "obj"), &file));
    if (file.empty()) return r.Fail(Child(ptr, "obj"), "OBJ path is empty");
    std::string full = file[0] == '/' ? file : FolderOf(r.origin()) + file;
    r.NoteFileRead(full);
    Status st = ReadObjMesh(full, &out->vertices, &out->triangles);
    if (!st.ok())
      return Status::Error(st.code(), "%s: %s: %s", r.origin().c_str(), Child(ptr, "obj").c_str(),
                           st.message());
    return Status::Ok();
  }
  MYOFACE_RETURN_IF_ERROR(r.CheckKeys(mesh, ptr, {"vertices", "triangles"}));
  const Json* verts = nullptr;
  const Json* tris = nullptr;
  MYOFACE_RETURN_IF_ERROR(r.Find(mesh, ptr, "vertices", true, &verts));
  MYOFACE_RETURN_IF_ERROR(r.Find(mesh, ptr, "triangles", true, &tris));
  const std::string vptr = Child(ptr, "vertices"), tptr = Child(ptr, "triangles");
  MYOFACE_RETURN_IF_ERROR(r.Array(*verts, vptr, UINT32_MAX));
  MYOFACE_RETURN_IF_ERROR(r.Array(*tris, tptr, UINT32_MAX));
  if (verts->empty()) return r.Fail(vptr, "mesh has no vertices");
  if (tris->empty()) return r.Fail(tptr, "mesh has no triangles");
  out->vertices.resize(verts->size());
  for (size_t i = 0; i < verts->size(); ++i)
    MYOFACE_RETURN_IF_ERROR(r.Vec3((*verts)[i], Child(vptr, i), &out->vertices[i]));
  out->triangles.resize(tris->size());
  const long long last = static_cast<long long>(verts->size()) - 1;
  for (size_t i = 0; i < tris->size(); ++i) {
    const Json& t = (*tris)[i];
    const std::string p = Child(tptr, i);
    if (!t.is_array() || t.size() != 3)
      return r.Fail(p, "expected [a, b, c] (0-based vertex indices), got %s", Describe(t).c_str());
    for (size_t k = 0; k < 3; ++k) {
      long long v = 0;
      MYOFACE_RETURN_IF_ERROR(r.Integer(t[k], Child(p, k), 0, last, &v));
      out->triangles[i][k] = static_cast<uint32_t>(v);
    }
  }
  return Status::Ok();
}

Status ReadGroups(const Reader& r, const Json& groups, const std::string& ptr, size_t vertex_count,
                  RigSource* out) {
  MYOFACE_RETURN_IF_ERROR(r.Object(groups, ptr));
  for (auto it = groups.begin(); it != groups.end(); ++it) {
    const std::string gptr = Child(ptr, it.key());
    VertexGroupSource g;
    g.name = it.key();
    MYOFACE_RETURN_IF_ERROR(r.String(Json(it.key()), gptr, &g.name, /*is_name=*/true));
    MYOFACE_RETURN_IF_ERROR(r.Array(it.value(), gptr, vertex_count));
    std::set<uint32_t> seen;
    for (size_t i = 0; i < it.value().size(); ++i) {
      const Json& m = it.value()[i];
      const std::string mptr = Child(gptr, i);
      if (!m.is_array() || m.size() != 2)
        return r.Fail(mptr, "expected [vertex_index, weight], got %s", Describe(m).c_str());
      long long v = 0;
      float w = 0;
      MYOFACE_RETURN_IF_ERROR(
          r.Integer(m[0], Child(mptr, 0), 0, static_cast<long long>(vertex_count) - 1, &v));
      MYOFACE_RETURN_IF_ERROR(r.Number(m[1], Child(mptr, 1), &w));
      if (!(w >= 0.0f && w <= 1.0f))
        return r.Fail(Child(mptr, 1), "weight %g is outside 0..1", static_cast<double>(w));
      if (!seen.insert(static_cast<uint32_t>(v)).second)
        return r.Fail(Child(mptr, 0), "vertex %lld is listed twice in group \"%s\"", v,
                      g.name.c_str());
      g.members.emplace_back(static_cast<uint32_t>(v), w);
    }
    out->groups.push_back(std::move(g));
  }
  return Status::Ok();
}

struct KindInfo {
  const char* name;
  MuscleKind kind;
};
constexpr KindInfo kKinds[] = {
    {"linear", MuscleKind::kLinear},     {"radial", MuscleKind::kRadial},
    {"geoface", MuscleKind::kGeoface},   {"sphincter", MuscleKind::kSphincter},
    {"rotation", MuscleKind::kRotation},
};

Status ReadMuscle(const Reader& r, const Json& m, const std::string& ptr, MuscleSource* out) {
  MYOFACE_RETURN_IF_ERROR(r.Object(m, ptr));
  const Json* f = nullptr;
  MYOFACE_RETURN_IF_ERROR(r.Find(m, ptr, "name", true, &f));
  MYOFACE_RETURN_IF_ERROR(r.String(*f, Child(ptr, "name"), &out->name, true));
  MYOFACE_RETURN_IF_ERROR(r.Find(m, ptr, "kind", true, &f));
  std::string kind;
  MYOFACE_RETURN_IF_ERROR(r.String(*f, Child(ptr, "kind"), &kind));
  bool known = false;
  for (const auto& k : kKinds)
    if (kind == k.name) out->kind = k.kind, known = true;
  if (!known)
    return r.Fail(Child(ptr, "kind"),
                  "unknown muscle kind \"%.40s\" (expected linear, radial, geoface, sphincter "
                  "or rotation)",
                  kind.c_str());

  // Common fields, then the kind's own; anything else is reported as not used by the kind.
  const std::string context = "(not a field of kind \"" + kind + "\")";
  switch (out->kind) {
    case MuscleKind::kLinear:
    case MuscleKind::kGeoface:
      MYOFACE_RETURN_IF_ERROR(
          r.CheckKeys(m, ptr,
                      {"name", "kind", "range", "au", "mirror_of", "group", "group_mode",
                       "attachment", "insertion", "zone_deg", "fall_start", "fall_end"},
                      context.c_str()));
      break;
    case MuscleKind::kRadial:
      MYOFACE_RETURN_IF_ERROR(r.CheckKeys(m, ptr,
                                          {"name", "kind", "range", "au", "mirror_of", "group",
                                           "group_mode", "attachment", "insertion", "radius"},
                                          context.c_str()));
      break;
    case MuscleKind::kSphincter:
      MYOFACE_RETURN_IF_ERROR(r.CheckKeys(m, ptr,
                                          {"name", "kind", "range", "au", "mirror_of", "group",
                                           "group_mode", "center", "axis_x", "normal", "semi_axes"},
                                          context.c_str()));
      break;
    case MuscleKind::kRotation:
      MYOFACE_RETURN_IF_ERROR(r.CheckKeys(m, ptr,
                                          {"name", "kind", "range", "au", "mirror_of", "group",
                                           "group_mode", "pivot", "axis", "degrees_per_unit"},
                                          context.c_str()));
      break;
  }

  MYOFACE_RETURN_IF_ERROR(r.Find(m, ptr, "range", false, &f));
  if (f) {
    const std::string p = Child(ptr, "range");
    if (!f->is_array() || f->size() != 2)
      return r.Fail(p, "expected [lo, hi], got %s", Describe(*f).c_str());
    MYOFACE_RETURN_IF_ERROR(r.Number((*f)[0], Child(p, 0), &out->range_lo));
    MYOFACE_RETURN_IF_ERROR(r.Number((*f)[1], Child(p, 1), &out->range_hi));
    if (!(out->range_lo < out->range_hi))
      return r.Fail(p, "range [%g, %g] is empty (need lo < hi)", static_cast<double>(out->range_lo),
                    static_cast<double>(out->range_hi));
  }
  MYOFACE_RETURN_IF_ERROR(r.Find(m, ptr, "au", false, &f));
  if (f) {
    const std::string p = Child(ptr, "au");
    MYOFACE_RETURN_IF_ERROR(r.Array(*f, p, kMaxAusPerMuscle));
    for (size_t i = 0; i < f->size(); ++i) {
      long long au = 0;
      MYOFACE_RETURN_IF_ERROR(r.Integer((*f)[i], Child(p, i), 1, 99, &au));
      out->action_units.push_back(static_cast<int>(au));
    }
  }
  MYOFACE_RETURN_IF_ERROR(r.Find(m, ptr, "mirror_of", false, &f));
  if (f) MYOFACE_RETURN_IF_ERROR(r.String(*f, Child(ptr, "mirror_of"), &out->mirror_of, true));
  MYOFACE_RETURN_IF_ERROR(r.Find(m, ptr, "group", out->kind == MuscleKind::kRotation, &f));
  if (f) {
    MYOFACE_RETURN_IF_ERROR(r.String(*f, Child(ptr, "group"), &out->group, true));
    out->group_mode = GroupMode::kWeight;
  }
  MYOFACE_RETURN_IF_ERROR(r.Find(m, ptr, "group_mode", false, &f));
  if (f) {
    const std::string p = Child(ptr, "group_mode");
    std::string mode;
    MYOFACE_RETURN_IF_ERROR(r.String(*f, p, &mode));
    if (out->group.empty()) return r.Fail(p, "group_mode given without \"group\"");
    if (mode == "weight")
      out->group_mode = GroupMode::kWeight;
    else if (mode == "exclude")
      out->group_mode = GroupMode::kExclude;
    else
      return r.Fail(p, "unknown group_mode \"%.40s\" (expected weight or exclude)", mode.c_str());
    if (out->kind == MuscleKind::kRotation && out->group_mode != GroupMode::kWeight)
      return r.Fail(p, "a rotation muscle needs group_mode \"weight\"");
  }

  auto vec = [&](const char* key, Vec3f* v) -> Status {
    const Json* field = nullptr;
    MYOFACE_RETURN_IF_ERROR(r.Find(m, ptr, key, true, &field));
    return r.Vec3(*field, Child(ptr, key), v);
  };
  auto num = [&](const char* key, float* v) -> Status {
    const Json* field = nullptr;
    MYOFACE_RETURN_IF_ERROR(r.Find(m, ptr, key, true, &field));
    return r.Number(*field, Child(ptr, key), v);
  };
  switch (out->kind) {
    case MuscleKind::kLinear:
    case MuscleKind::kGeoface:
      MYOFACE_RETURN_IF_ERROR(vec("attachment", &out->attachment));
      MYOFACE_RETURN_IF_ERROR(vec("insertion", &out->insertion));
      MYOFACE_RETURN_IF_ERROR(num("zone_deg", &out->zone_deg));
      MYOFACE_RETURN_IF_ERROR(num("fall_start", &out->fall_start));
      MYOFACE_RETURN_IF_ERROR(num("fall_end", &out->fall_end));
      break;
    case MuscleKind::kRadial:
      MYOFACE_RETURN_IF_ERROR(vec("attachment", &out->attachment));
      MYOFACE_RETURN_IF_ERROR(vec("insertion", &out->insertion));
      MYOFACE_RETURN_IF_ERROR(num("radius", &out->radius));
      break;
    case MuscleKind::kSphincter: {
      MYOFACE_RETURN_IF_ERROR(vec("center", &out->center));
      MYOFACE_RETURN_IF_ERROR(vec("axis_x", &out->axis_x));
      MYOFACE_RETURN_IF_ERROR(vec("normal", &out->normal));
      MYOFACE_RETURN_IF_ERROR(r.Find(m, ptr, "semi_axes", true, &f));
      const std::string p = Child(ptr, "semi_axes");
      if (!f->is_array() || f->size() != 2)
        return r.Fail(p, "expected [a, b], got %s", Describe(*f).c_str());
      MYOFACE_RETURN_IF_ERROR(r.Number((*f)[0], Child(p, 0), &out->semi_a));
      MYOFACE_RETURN_IF_ERROR(r.Number((*f)[1], Child(p, 1), &out->semi_b));
      break;
    }
    case MuscleKind::kRotation:
      MYOFACE_RETURN_IF_ERROR(vec("pivot", &out->pivot));
      MYOFACE_RETURN_IF_ERROR(vec("axis", &out->axis));
      MYOFACE_RETURN_IF_ERROR(num("degrees_per_unit", &out->degrees_per_unit));
      break;
  }
  return Status::Ok();
}

Status ReadFeaturePoint(const Reader& r, const Json& j, const std::string& ptr, size_t vertex_count,
                        FeaturePointSource* out) {
  MYOFACE_RETURN_IF_ERROR(r.Object(j, ptr));
  MYOFACE_RETURN_IF_ERROR(r.CheckKeys(j, ptr, {"name", "vertex", "ibug", "fdp", "rigid"}));
  const Json* f = nullptr;
  MYOFACE_RETURN_IF_ERROR(r.Find(j, ptr, "name", true, &f));
  MYOFACE_RETURN_IF_ERROR(r.String(*f, Child(ptr, "name"), &out->name, true));
  MYOFACE_RETURN_IF_ERROR(r.Find(j, ptr, "vertex", true, &f));
  long long v = 0;
  MYOFACE_RETURN_IF_ERROR(
      r.Integer(*f, Child(ptr, "vertex"), 0, static_cast<long long>(vertex_count) - 1, &v));
  out->vertex = static_cast<uint32_t>(v);
  MYOFACE_RETURN_IF_ERROR(r.Find(j, ptr, "ibug", false, &f));
  if (f) {
    MYOFACE_RETURN_IF_ERROR(r.Integer(*f, Child(ptr, "ibug"), -1, 67, &v));
    out->ibug = static_cast<int>(v);
  }
  MYOFACE_RETURN_IF_ERROR(r.Find(j, ptr, "fdp", false, &f));
  if (f) MYOFACE_RETURN_IF_ERROR(r.String(*f, Child(ptr, "fdp"), &out->fdp));
  if (out->fdp.size() >= static_cast<size_t>(kMaxFdpBytes))
    return r.Fail(Child(ptr, "fdp"), "FDP label \"%.20s\" is longer than %d bytes",
                  out->fdp.c_str(), kMaxFdpBytes - 1);
  MYOFACE_RETURN_IF_ERROR(r.Find(j, ptr, "rigid", false, &f));
  if (f) {
    if (!f->is_boolean())
      return r.Fail(Child(ptr, "rigid"), "expected true or false, got %s", Describe(*f).c_str());
    out->rigid = f->get<bool>();
  }
  return Status::Ok();
}

Status ReadExpression(const Reader& r, const Json& j, const std::string& ptr, const RigSource& rig,
                      ExpressionSource* out) {
  MYOFACE_RETURN_IF_ERROR(r.Object(j, ptr));
  MYOFACE_RETURN_IF_ERROR(r.CheckKeys(j, ptr, {"name", "contractions"}));
  const Json* f = nullptr;
  MYOFACE_RETURN_IF_ERROR(r.Find(j, ptr, "name", true, &f));
  MYOFACE_RETURN_IF_ERROR(r.String(*f, Child(ptr, "name"), &out->name, true));
  MYOFACE_RETURN_IF_ERROR(r.Find(j, ptr, "contractions", true, &f));
  const std::string cptr = Child(ptr, "contractions");
  MYOFACE_RETURN_IF_ERROR(r.Object(*f, cptr));
  for (auto it = f->begin(); it != f->end(); ++it) {
    const std::string p = Child(cptr, it.key());
    const MuscleSource* muscle = nullptr;
    for (const auto& m : rig.muscles)
      if (m.name == it.key()) muscle = &m;
    if (!muscle) return r.Fail(p, "no muscle named \"%.48s\"", it.key().c_str());
    float value = 0;
    MYOFACE_RETURN_IF_ERROR(r.Number(it.value(), p, &value));
    if (value < muscle->range_lo || value > muscle->range_hi)
      return r.Fail(p, "contraction %g is outside the muscle's range [%g, %g]",
                    static_cast<double>(value), static_cast<double>(muscle->range_lo),
                    static_cast<double>(muscle->range_hi));
    out->contractions.emplace_back(it.key(), value);
  }
  return Status::Ok();
}

template <typename T>
Status CheckUniqueNames(const Reader& r, const std::vector<T>& items, const std::string& ptr) {
  std::set<std::string> seen;
  for (size_t i = 0; i < items.size(); ++i)
    if (!seen.insert(items[i].name).second)
      return r.Fail(Child(Child(ptr, i), "name"), "duplicate name \"%s\"", items[i].name.c_str());
  return Status::Ok();
}

Status ReadDocument(const Reader& r, const Json& doc, RigSource* out) {
  MYOFACE_RETURN_IF_ERROR(r.Object(doc, ""));
  MYOFACE_RETURN_IF_ERROR(
      r.CheckKeys(doc, "",
                  {"format", "version", "name", "units", "mesh", "vertex_groups", "muscles",
                   "feature_points", "expressions"}));
  const Json* f = nullptr;
  MYOFACE_RETURN_IF_ERROR(r.Find(doc, "", "format", true, &f));
  std::string format;
  MYOFACE_RETURN_IF_ERROR(r.String(*f, "/format", &format));
  if (format != "myoface-rig")
    return r.Fail("/format", "expected \"myoface-rig\", got \"%.40s\"", format.c_str());
  MYOFACE_RETURN_IF_ERROR(r.Find(doc, "", "version", true, &f));
  if (!f->is_number_integer() || f->get<long long>() != 1)
    return r.Fail("/version", "unsupported version %s (this build reads version 1)",
                  Describe(*f).c_str());
  MYOFACE_RETURN_IF_ERROR(r.Find(doc, "", "name", true, &f));
  MYOFACE_RETURN_IF_ERROR(r.String(*f, "/name", &out->name, true));
  MYOFACE_RETURN_IF_ERROR(r.Find(doc, "", "units", false, &f));
  if (f) MYOFACE_RETURN_IF_ERROR(r.String(*f, "/units", &out->units));
  if (out->units.size() >= static_cast<size_t>(kMaxUnitsBytes))
    return r.Fail("/units", "\"%.20s\" is longer than %d bytes", out->units.c_str(),
                  kMaxUnitsBytes - 1);

  MYOFACE_RETURN_IF_ERROR(r.Find(doc, "", "mesh", true, &f));
  MYOFACE_RETURN_IF_ERROR(ReadMesh(r, *f, "/mesh", out));
  const size_t vertex_count = out->vertices.size();

  MYOFACE_RETURN_IF_ERROR(r.Find(doc, "", "vertex_groups", false, &f));
  if (f) MYOFACE_RETURN_IF_ERROR(ReadGroups(r, *f, "/vertex_groups", vertex_count, out));

  MYOFACE_RETURN_IF_ERROR(r.Find(doc, "", "muscles", true, &f));
  MYOFACE_RETURN_IF_ERROR(r.Array(*f, "/muscles", kMaxMuscles));
  if (f->empty()) return r.Fail("/muscles", "a rig needs at least one muscle");
  out->muscles.resize(f->size());
  for (size_t i = 0; i < f->size(); ++i) {
    const std::string p = Child("/muscles", i);
    MYOFACE_RETURN_IF_ERROR(ReadMuscle(r, (*f)[i], p, &out->muscles[i]));
    const std::string& group = out->muscles[i].group;
    if (!group.empty()) {
      bool exists = false;
      for (const auto& g : out->groups) exists = exists || g.name == group;
      if (!exists) return r.Fail(Child(p, "group"), "no vertex group named \"%s\"", group.c_str());
    }
  }
  MYOFACE_RETURN_IF_ERROR(CheckUniqueNames(r, out->muscles, "/muscles"));
  for (size_t i = 0; i < out->muscles.size(); ++i) {
    const std::string& twin = out->muscles[i].mirror_of;
    if (twin.empty()) continue;
    bool exists = false;
    for (const auto& m : out->muscles) exists = exists || m.name == twin;
    if (!exists)
      return r.Fail(Child(Child("/muscles", i), "mirror_of"), "no muscle named \"%s\"",
                    twin.c_str());
  }

  MYOFACE_RETURN_IF_ERROR(r.Find(doc, "", "feature_points", true, &f));
  MYOFACE_RETURN_IF_ERROR(r.Array(*f, "/feature_points", kMaxFeaturePoints));
  out->feature_points.resize(f->size());
  for (size_t i = 0; i < f->size(); ++i)
    MYOFACE_RETURN_IF_ERROR(ReadFeaturePoint(r, (*f)[i], Child("/feature_points", i), vertex_count,
                                             &out->feature_points[i]));
  MYOFACE_RETURN_IF_ERROR(CheckUniqueNames(r, out->feature_points, "/feature_points"));

  MYOFACE_RETURN_IF_ERROR(r.Find(doc, "", "expressions", false, &f));
  if (f) {
    MYOFACE_RETURN_IF_ERROR(r.Array(*f, "/expressions", kMaxExpressions));
    out->expressions.resize(f->size());
    for (size_t i = 0; i < f->size(); ++i)
      MYOFACE_RETURN_IF_ERROR(
          ReadExpression(r, (*f)[i], Child("/expressions", i), *out, &out->expressions[i]));
    MYOFACE_RETURN_IF_ERROR(CheckUniqueNames(r, out->expressions, "/expressions"));
  }
  return Status::Ok();
}

}  // namespace

Status ParseRigJson(const std::string& text, const std::string& origin, RigSource* out,
                    std::vector<std::string>* files_read) {
  *out = RigSource();
  Reader r(origin, files_read);
  Json doc;
  try {
    doc = Json::parse(text);
  } catch (const Json::exception& e) {
    // e.what() is "[json.exception.parse_error.101] parse error at line 3, column 7: ...".
    // Catch the base class: a number too large for a double ("1e400") is thrown as
    // out_of_range.406, not parse_error (found by fuzz_rig_json: it reached std::terminate).
    const char* what = e.what();
    const char* tail = std::strstr(what, "] ");
    return Status::Error(StatusCode::kParseError, "%s: invalid JSON: %s", origin.c_str(),
                         tail ? tail + 2 : what);
  }
  Status st;
  try {
    st = ReadDocument(r, doc, out);
  } catch (const std::exception& e) {  // defensive: a nlohmann type error we did not foresee
    st = Status::Error(StatusCode::kInternal, "%s: %s", origin.c_str(), e.what());
  }
  if (!st.ok()) {
    *out = RigSource();
    return st;
  }
  st = ValidateRigSource(*out);
  if (!st.ok()) {
    *out = RigSource();
    return Status::Error(st.code(), "%s: %s", origin.c_str(), st.message());
  }
  return Status::Ok();
}

Status LoadRigJson(const std::string& path, RigSource* out, std::vector<std::string>* files_read) {
  // Checked before reading: a regular file, no larger than kMaxRigFileBytes (a 1 GB
  // JSON or a link to /dev/zero was a std::bad_alloc).
  std::string text;
  Status st = ReadWholeFile(path, kMaxRigFileBytes, &text);
  if (!st.ok()) return Status::Error(st.code(), "rig JSON %s", st.message());
  if (files_read) files_read->push_back(path);
  return ParseRigJson(text, path, out, files_read);
}

}  // namespace myoface::rigc
