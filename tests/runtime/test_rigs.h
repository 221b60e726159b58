#pragma once
// Small hand-made rigs for the runtime tests: a planar grid with a few extra vertices placed
// on the muscles' zone borders, and helpers to compile and load them.
#include <cstdint>
#include <memory>
#include <vector>

#include "myoface/core/status.h"
#include "myoface/runtime/arena.h"
#include "myoface/runtime/rig.h"
#include "myoface/runtime/rig_source.h"

namespace myoface::test {

/// n x n grid of vertices in the plane z = 0, spacing `step`, centred on the origin, with
/// two triangles per cell.
RigSource MakeGridRig(int n, float step);

/// Appends a vertex and returns its index.
uint32_t AddVertex(RigSource* rig, float x, float y, float z);

/// The rig used by most tests: a 21 x 21 grid (step 0.5) plus border vertices, one muscle
/// of every kind (linear, geoface, radial, sphincter, rotation), a weighted and an excluded
/// group, feature points and expressions.
RigSource MakeAllKindsRig();

/// A synthetic face-sized rig for benchmarks: a 45 x 45 (2025-vertex) curved sheet about
/// 120 units wide, `muscles` muscles placed with a fixed seed (linear, geoface, sphincter and
/// radial kinds; plus one jaw rotation when `with_jaw`). Each muscle reaches a few percent
/// of the vertices, as on a real face.
RigSource MakeSyntheticFaceRig(int muscles, bool with_jaw, uint32_t seed = 12345);

/// A compiled and loaded rig that owns its blob and arena.
struct LoadedRig {
  std::vector<uint8_t> blob;
  std::vector<unsigned char> arena_buffer;
  std::unique_ptr<Arena> arena;
  const Rig* rig = nullptr;
};

/// Compiles and loads `src`; fails the calling test (ADD_FAILURE) and returns a null rig on error.
LoadedRig CompileAndLoad(const RigSource& src, std::size_t extra_arena = 0);

}  // namespace myoface::test
