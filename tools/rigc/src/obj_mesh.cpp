// OBJ mesh reading (tinyobjloader) and writing (plain text) for rigs.
#include "myoface/rigc/obj_mesh.h"

#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <sstream>

#include <tiny_obj_loader.h>

#include "myoface/rigc/rig_file.h"
#include "myoface/runtime/whole_file.h"

namespace myoface::rigc {

std::string FloatToText(float value) {
  // std::to_chars without a precision gives the shortest text that parses back to the
  // same float, so a rig written and read again is bit-identical and still readable.
  char buf[32];
  auto res = std::to_chars(buf, buf + sizeof(buf), value);
  return std::string(buf, res.ptr);
}

namespace {

// A rig uses no materials: `mtllib` is never opened (tinyobjloader would open any path it
// names, relative to the working directory, and read it whole: `mtllib /dev/zero` grew
// until the OOM killer).
class NoMaterials : public tinyobj::MaterialReader {
 public:
  bool operator()(const std::string&, std::vector<tinyobj::material_t>*,
                  std::map<std::string, int>*, std::string*, std::string*) override {
    return true;
  }
};

// What tinyobjloader does not check (it parses numbers its own way): a vertex coordinate
// that is not a finite number (`nan`, `inf`, `1e999`, junk) silently became 0, and a face
// index beyond an int wrapped to a valid-looking vertex. Each is an error naming the line.
Status CheckObjNumbers(const std::string& path, const std::string& text) {
  std::size_t line_start = 0;
  for (int line = 1; line_start < text.size(); ++line) {
    std::size_t end = text.find('\n', line_start);
    if (end == std::string::npos) end = text.size();
    std::string l = text.substr(line_start, end - line_start);
    line_start = end + 1;
    const std::size_t hash = l.find('#');
    if (hash != std::string::npos) l.resize(hash);
    std::istringstream in(l);
    std::string tag, token;
    in >> tag;
    if (tag == "v") {
      for (int k = 0; k < 3 && in >> token; ++k) {
        char* stop = nullptr;
        const double v = std::strtod(token.c_str(), &stop);
        if (*stop != '\0' || !std::isfinite(v) || std::fabs(v) > 3.4e38)
          return Status::Error(StatusCode::kParseError,
                               "%s:%d: vertex coordinate '%s' is not a finite number", path.c_str(),
                               line, token.c_str());
      }
    } else if (tag == "f") {
      while (in >> token) {
        char* stop = nullptr;
        errno = 0;
        const long long v = std::strtoll(token.c_str(), &stop, 10);
        if (stop == token.c_str() || errno == ERANGE || v > INT_MAX || v < -INT_MAX)
          return Status::Error(StatusCode::kParseError,
                               "%s:%d: face index '%s' is not a vertex number", path.c_str(), line,
                               token.c_str());
      }
    }
  }
  return Status::Ok();
}

}  // namespace

Status ReadObjMesh(const std::string& path, std::vector<Vec3f>* vertices,
                   std::vector<std::array<uint32_t, 3>>* triangles) {
  // Read whole after the checks of whole_file.h (regular file, at most kMaxRigFileBytes).
  std::string text;
  Status read = ReadWholeFile(path, kMaxRigFileBytes, &text);
  if (!read.ok()) return Status::Error(read.code(), "OBJ mesh %s", read.message());
  MYOFACE_RETURN_IF_ERROR(CheckObjNumbers(path, text));
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn, err;
  std::istringstream stream(text);
  NoMaterials no_materials;
  // triangulate = false: tinyobjloader's own triangulation does not promise fan order,
  // and the rig format does (a b c, a c d, ...), so polygons are split here.
  bool ok = tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &stream, &no_materials,
                             /*triangulate=*/false);
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
    return Status::Error(StatusCode::kNotFound, "%s: cannot read OBJ mesh: %s", path.c_str(),
                         err.empty() ? "unknown error" : err.c_str());
  }
  const size_t vertex_count = attrib.vertices.size() / 3;
  if (vertex_count == 0)
    return Status::Error(StatusCode::kParseError, "%s: OBJ mesh has no vertices ('v' lines)",
                         path.c_str());
  vertices->clear();
  vertices->reserve(vertex_count);
  for (size_t i = 0; i < vertex_count; ++i)
    vertices->push_back(
        {attrib.vertices[3 * i], attrib.vertices[3 * i + 1], attrib.vertices[3 * i + 2]});
  triangles->clear();
  size_t face_number = 0;
  for (const auto& shape : shapes) {
    size_t offset = 0;
    for (unsigned int n : shape.mesh.num_face_vertices) {
      ++face_number;
      if (n < 3)
        return Status::Error(StatusCode::kParseError, "%s: face %zu has %u vertices (need >= 3)",
                             path.c_str(), face_number, n);
      uint32_t idx[3] = {0, 0, 0};
      for (unsigned int k = 0; k < n; ++k) {
        int v = shape.mesh.indices[offset + k].vertex_index;
        if (v < 0 || static_cast<size_t>(v) >= vertex_count)
          return Status::Error(StatusCode::kParseError,
                               "%s: face %zu refers to vertex %d, mesh has %zu vertices",
                               path.c_str(), face_number, v + 1, vertex_count);
        if (k < 2) {
          idx[k] = static_cast<uint32_t>(v);
        } else {
          idx[2] = static_cast<uint32_t>(v);
          triangles->push_back({idx[0], idx[1], idx[2]});
          idx[1] = idx[2];
        }
      }
      offset += n;
    }
  }
  if (triangles->empty())
    return Status::Error(StatusCode::kParseError, "%s: OBJ mesh has no faces ('f' lines)",
                         path.c_str());
  return Status::Ok();
}

Status WriteObjMesh(const std::string& path, const float* xyz, size_t vertex_count,
                    const std::vector<std::array<uint32_t, 3>>& triangles,
                    const std::string& comment) {
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "wb"), &std::fclose);
  if (!f) return Status::Error(StatusCode::kIoError, "%s: cannot open for writing", path.c_str());
  if (!comment.empty()) std::fprintf(f.get(), "# %s\n", comment.c_str());
  for (size_t i = 0; i < vertex_count; ++i)
    std::fprintf(f.get(), "v %s %s %s\n", FloatToText(xyz[3 * i]).c_str(),
                 FloatToText(xyz[3 * i + 1]).c_str(), FloatToText(xyz[3 * i + 2]).c_str());
  for (const auto& t : triangles)
    std::fprintf(f.get(), "f %u %u %u\n", t[0] + 1, t[1] + 1, t[2] + 1);
  if (std::fflush(f.get()) != 0 || std::ferror(f.get()))
    return Status::Error(StatusCode::kIoError, "%s: write failed", path.c_str());
  return Status::Ok();
}

}  // namespace myoface::rigc
