// Parke–Waters "simple face" importer (see waters_import.h). The four files are
// whitespace-separated text; every token is read with its line number so that a broken
// file is reported as "<dir>/index.dat:17: ..." and never crashes the importer.
#include "myoface/rigc/waters_import.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "myoface/core/limits.h"
#include "myoface/runtime/rig_validate.h"

namespace myoface::rigc {
namespace {

// The file formats are fixed by the original program, so are these counts.
constexpr int kPolygonTriangleMarker = 1000;  // index.dat: "1000 a b c" is a triangle
constexpr int kClampFieldCount = 1;           // muscle.dat's unused 4th number

struct Token {
  std::string text;
  int line = 0;
};

// A whole small file as tokens with line numbers. Like the original program, a reader
// takes exactly the declared number of records and ignores what follows: the distributed
// index.dat has one more polygon after a blank line than its count says, and the
// published mesh (478 vertices, 876 triangles) is the one without it.
class TokenFile {
 public:
  Status Open(const std::string& dir, const char* name) {
    path_ = dir.empty() || dir.back() == '/' ? dir + name : dir + "/" + name;
    std::ifstream in(path_, std::ios::binary);
    if (!in) return Status::Error(StatusCode::kNotFound, "%s: cannot open", path_.c_str());
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      std::istringstream words(line);
      std::string w;
      while (words >> w) tokens_.push_back({w, number});
    }
    last_line_ = number;
    if (in.bad()) return Status::Error(StatusCode::kIoError, "%s: read failed", path_.c_str());
    return Status::Ok();
  }

  // "path:line: message"
  Status Fail(int line, const char* what, const std::string& detail = "") const {
    return Status::Error(StatusCode::kParseError, "%s:%d: %s%s", path_.c_str(), line, what,
                         detail.c_str());
  }

  // The next token; `what` describes it for the truncation message.
  Status Next(const char* what, Token* out) {
    if (pos_ >= tokens_.size())
      return Fail(last_line_ + 1, "unexpected end of file, expected ", what);
    *out = tokens_[pos_++];
    return Status::Ok();
  }

  Status Int(const char* what, long* value, int* line) {
    Token t;
    MYOFACE_RETURN_IF_ERROR(Next(what, &t));
    char* end = nullptr;
    errno = 0;
    long v = std::strtol(t.text.c_str(), &end, 10);
    if (errno != 0 || end == t.text.c_str() || *end != '\0')
      return Fail(t.line, "bad integer \"", t.text + "\" for " + what);
    *value = v;
    if (line) *line = t.line;
    return Status::Ok();
  }

  Status Float(const char* what, float* value) {
    Token t;
    MYOFACE_RETURN_IF_ERROR(Next(what, &t));
    char* end = nullptr;
    errno = 0;
    float v = std::strtof(t.text.c_str(), &end);
    if (errno != 0 || end == t.text.c_str() || *end != '\0' || !std::isfinite(v))
      return Fail(t.line, "bad number \"", t.text + "\" for " + what);
    *value = v;
    return Status::Ok();
  }

  Status Vec(const char* what, Vec3f* v) {
    for (int k = 0; k < 3; ++k) MYOFACE_RETURN_IF_ERROR(Float(what, &(*v)[k]));
    return Status::Ok();
  }

  // Reads the leading count and checks it against the expected range.
  Status Count(const char* what, long lo, long hi, long* count) {
    int line = 0;
    MYOFACE_RETURN_IF_ERROR(Int(what, count, &line));
    if (*count < lo || *count > hi)
      return Fail(line, "count out of range: ",
                  std::to_string(*count) + " " + what + " (expected " + std::to_string(lo) + ".." +
                      std::to_string(hi) + ")");
    return Status::Ok();
  }

 private:
  std::string path_;
  std::vector<Token> tokens_;
  size_t pos_ = 0;
  int last_line_ = 0;
};

// Exact-position key for welding; -0 and +0 are the same position.
using PositionKey = std::array<float, 3>;
PositionKey KeyOf(const Vec3f& v) {
  return {v[0] == 0.0f ? 0.0f : v[0], v[1] == 0.0f ? 0.0f : v[1], v[2] == 0.0f ? 0.0f : v[2]};
}

Status ReadMesh(const std::string& dir, RigSource* out) {
  TokenFile faceline;
  MYOFACE_RETURN_IF_ERROR(faceline.Open(dir, "faceline.dat"));
  long n = 0;
  MYOFACE_RETURN_IF_ERROR(faceline.Count("vertices", 1, 1000000, &n));
  std::vector<Vec3f> half(static_cast<size_t>(n));
  for (auto& v : half) MYOFACE_RETURN_IF_ERROR(faceline.Vec("vertex coordinate", &v));

  // Full face = half face + its mirror image in x = 0, welded by exact position: the
  // midline vertices (x = 0) mirror onto themselves and are shared by both halves.
  std::map<PositionKey, uint32_t> index_of;
  std::vector<uint32_t> left(half.size()), right(half.size());
  auto add = [&](const Vec3f& p) {
    auto [it, inserted] = index_of.emplace(KeyOf(p), static_cast<uint32_t>(out->vertices.size()));
    if (inserted) out->vertices.push_back(KeyOf(p));
    return it->second;
  };
  for (size_t i = 0; i < half.size(); ++i) left[i] = add(half[i]);
  for (size_t i = 0; i < half.size(); ++i) right[i] = add({-half[i][0], half[i][1], half[i][2]});

  TokenFile index;
  MYOFACE_RETURN_IF_ERROR(index.Open(dir, "index.dat"));
  long polygons = 0;
  MYOFACE_RETURN_IF_ERROR(index.Count("polygons", 1, 1000000, &polygons));
  std::vector<std::array<uint32_t, 3>> half_tris;
  for (long p = 0; p < polygons; ++p) {
    long v[4] = {0, 0, 0, 0};
    int line = 0;
    MYOFACE_RETURN_IF_ERROR(index.Int("polygon vertex index", &v[0], &line));
    for (int k = 1; k < 4; ++k)
      MYOFACE_RETURN_IF_ERROR(index.Int("polygon vertex index", &v[k], nullptr));
    const bool triangle = v[0] == kPolygonTriangleMarker;
    for (int k = triangle ? 1 : 0; k < 4; ++k) {
      if (v[k] < 1 || v[k] > n)
        return index.Fail(line, "vertex index out of range: ",
                          std::to_string(v[k]) + " (faceline.dat has " + std::to_string(n) +
                              " vertices, 1-based)");
    }
    auto at = [&](int k) { return static_cast<uint32_t>(v[k] - 1); };  // 0-based, half face
    if (triangle) {
      half_tris.push_back({at(1), at(2), at(3)});
    } else {
      half_tris.push_back({at(0), at(1), at(2)});
      half_tris.push_back({at(0), at(2), at(3)});
    }
  }

  for (const auto& t : half_tris) out->triangles.push_back({left[t[0]], left[t[1]], left[t[2]]});
  // Mirroring flips orientation, so the mirrored copy is wound the other way round.
  for (const auto& t : half_tris) out->triangles.push_back({right[t[0]], right[t[2]], right[t[1]]});
  return Status::Ok();
}

Status ReadMuscles(const std::string& dir, RigSource* out) {
  TokenFile f;
  MYOFACE_RETURN_IF_ERROR(f.Open(dir, "muscle.dat"));
  long count = 0;
  MYOFACE_RETURN_IF_ERROR(f.Count("muscles", 1, kMaxMuscles, &count));
  for (long i = 0; i < count; ++i) {
    MuscleSource m;
    Token name;
    MYOFACE_RETURN_IF_ERROR(f.Next("muscle name", &name));
    if (name.text.size() >= static_cast<size_t>(kMaxNameBytes))
      return f.Fail(name.line, "muscle name too long: ", name.text);
    for (const auto& other : out->muscles)
      if (other.name == name.text) return f.Fail(name.line, "duplicate muscle name ", name.text);
    // A number where a name should be means the previous record had extra numbers.
    char* end = nullptr;
    std::strtod(name.text.c_str(), &end);
    if (end != name.text.c_str() && *end == '\0')
      return f.Fail(name.line, "expected a muscle name, got the number ", name.text);
    m.name = name.text;
    m.kind = MuscleKind::kGeoface;
    MYOFACE_RETURN_IF_ERROR(f.Vec("muscle head (insertion) coordinate", &m.insertion));
    MYOFACE_RETURN_IF_ERROR(f.Vec("muscle tail (attachment) coordinate", &m.attachment));
    MYOFACE_RETURN_IF_ERROR(f.Float("fall start", &m.fall_start));
    MYOFACE_RETURN_IF_ERROR(f.Float("fall end", &m.fall_end));
    MYOFACE_RETURN_IF_ERROR(f.Float("zone angle (degrees)", &m.zone_deg));
    float clamp = 0;
    for (int k = 0; k < kClampFieldCount; ++k) MYOFACE_RETURN_IF_ERROR(f.Float("clamp", &clamp));
    out->muscles.push_back(std::move(m));
  }
  // Left_X <-> Right_X twins, for symmetry checks downstream.
  for (auto& m : out->muscles) {
    std::string twin;
    if (m.name.rfind("Left_", 0) == 0)
      twin = "Right_" + m.name.substr(5);
    else if (m.name.rfind("Right_", 0) == 0)
      twin = "Left_" + m.name.substr(6);
    for (const auto& other : out->muscles)
      if (!twin.empty() && other.name == twin) m.mirror_of = twin;
  }
  return Status::Ok();
}

Status ReadExpressions(const std::string& dir, RigSource* out) {
  TokenFile f;
  MYOFACE_RETURN_IF_ERROR(f.Open(dir, "expression-macros.dat"));
  long count = 0;
  MYOFACE_RETURN_IF_ERROR(f.Count("expressions", 0, kMaxExpressions, &count));
  // Each expression lists every muscle once: muscles / 2 lines of Left/Right pairs.
  const size_t pairs = out->muscles.size();
  for (long e = 0; e < count; ++e) {
    ExpressionSource x;
    Token name;
    MYOFACE_RETURN_IF_ERROR(f.Next("expression name", &name));
    for (const auto& m : out->muscles)
      if (m.name == name.text)
        return f.Fail(name.line, "expected an expression name, got the muscle name ",
                      name.text + " (does the previous expression list too many muscles?)");
    if (name.text.size() >= static_cast<size_t>(kMaxNameBytes))
      return f.Fail(name.line, "expression name too long: ", name.text);
    x.name = name.text;
    for (size_t k = 0; k < pairs; ++k) {
      Token muscle;
      MYOFACE_RETURN_IF_ERROR(f.Next("muscle name", &muscle));
      bool known = false;
      for (const auto& m : out->muscles) known = known || m.name == muscle.text;
      if (!known)
        return f.Fail(muscle.line, "unknown muscle name ",
                      "\"" + muscle.text + "\" (not in muscle.dat)");
      for (const auto& [seen, v] : x.contractions)
        if (seen == muscle.text)
          return f.Fail(muscle.line, "muscle listed twice in expression: ", muscle.text);
      float value = 0;
      MYOFACE_RETURN_IF_ERROR(f.Float("contraction value", &value));
      x.contractions.emplace_back(muscle.text, value);
    }
    out->expressions.push_back(std::move(x));
  }
  return Status::Ok();
}

}  // namespace

Status ImportWaters(const std::string& dir, RigSource* out) {
  *out = RigSource();
  RigSource rig;
  rig.name = "parke-waters";
  rig.units = "waters";
  MYOFACE_RETURN_IF_ERROR(ReadMesh(dir, &rig));
  MYOFACE_RETURN_IF_ERROR(ReadMuscles(dir, &rig));
  MYOFACE_RETURN_IF_ERROR(ReadExpressions(dir, &rig));
  // Contraction bounds for the solver: from 0 to the largest value any macro uses,
  // rounded up to a whole unit (at least 1), the same for every muscle.
  float hi = 1.0f;
  for (const auto& x : rig.expressions)
    for (const auto& [name, v] : x.contractions) {
      if (v < 0.0f)
        return Status::Error(StatusCode::kParseError,
                             "%s/expression-macros.dat: expression %s: negative contraction "
                             "%g for %s",
                             dir.c_str(), x.name.c_str(), static_cast<double>(v), name.c_str());
      hi = std::max(hi, std::ceil(v));
    }
  for (auto& m : rig.muscles) {
    m.range_lo = 0.0f;
    m.range_hi = hi;
  }
  Status st = ValidateRigSource(rig);
  if (!st.ok())
    return Status::Error(st.code(), "%s: imported rig is invalid: %s", dir.c_str(), st.message());
  *out = std::move(rig);
  return Status::Ok();
}

}  // namespace myoface::rigc
