#pragma once
// Wavefront OBJ mesh input/output for rigs: only `v` and `f` matter. Reading uses
// tinyobjloader; writing is plain text so any tool can read a posed mesh.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "myoface/core/status.h"
#include "myoface/runtime/rig_source.h"

namespace myoface::rigc {

/// Reads the vertices (in file order) and faces of an OBJ file. Polygons are split in
/// fan order (a b c, a c d, ...). Normals, texture coordinates and groups are ignored.
Status ReadObjMesh(const std::string& path, std::vector<Vec3f>* vertices,
                   std::vector<std::array<uint32_t, 3>>* triangles);

/// Writes `vertex_count` vertices (xyz interleaved) and the triangles as an OBJ file,
/// vertex order unchanged, with an optional comment line at the top.
Status WriteObjMesh(const std::string& path, const float* xyz, size_t vertex_count,
                    const std::vector<std::array<uint32_t, 3>>& triangles,
                    const std::string& comment = "");

/// Shortest decimal text that reads back to exactly `value` (e.g. 0.1f -> "0.1").
std::string FloatToText(float value);

}  // namespace myoface::rigc
