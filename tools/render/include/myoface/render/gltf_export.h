#pragma once
// glTF 2.0 export of a rig (tinygltf) for avatar pipelines (three.js, Blender, VRM tools):
// the neutral mesh with vertex normals and a PBR metallic-roughness material, and morph
// targets (POSITION and NORMAL deltas) named in mesh.extras.targetNames, with
// **weight 1 = the muscle's far bound**: a muscle with range [lo, hi] is driven by
// weight t = c / far, far = the bound of larger magnitude (hi for every default muscle).
// Linear kinds (linear, radial, geoface, sphincter) are one target each, exactly far times
// their influence table. A rotation (jaw, lids) is not linear in c; it is a small power
// series: targets `<name>`, `<name>.t2` (and `<name>.t3` where two do not suffice) driven
// by t, t^2, t^3, least-squares fitted to the runtime Deformer's exact rotation so that
// the sum is within kGltfFitToleranceMm of it at every fit sample (tests/rig checks
// 0.1 mm between samples; docs/muscles.md gives the measured figures).
// mesh.extras.myoface lists every muscle's name, kind, range, far bound and target
// indices, so a driver needs nothing but the file. Units: the rig's (mm), with a node
// scale of 0.001 so viewers see metres.
#include <string>
#include <vector>

#include "myoface/core/status.h"
#include "myoface/runtime/rig.h"

namespace myoface::render {

/// Samples of t over the range used to fit a rotation's targets.
constexpr int kGltfFitSamples = 64;
/// Most targets (powers of t) one rotation may use.
constexpr int kGltfMaxPower = 3;
/// Largest distance (mm) a fitted rotation may be from the exact one at a fit sample; the
/// export uses the fewest powers (from 2) that meet it, and fails if kGltfMaxPower do not.
constexpr double kGltfFitToleranceMm = 0.05;

// Weight 1 of a muscle's target is MuscleFarBound(m) (runtime/rig.h).

/// The morph targets of muscle `i`, each [num_vertices*3]: the displacement of the muscle
/// at c = t * far is sum_k t^(k+1) * (*targets)[k]. Linear kinds: one target, exact.
Status MuscleMorphTargets(const Rig& rig, int i, std::vector<std::vector<float>>* targets);

/// Writes `rig` to `path` as glTF 2.0: binary .glb when `binary`, else .gltf with the
/// buffer embedded as a data URI. The file is written to `path`.tmp and renamed, so a
/// failure never leaves a partial file at `path`.
Status ExportGltf(const Rig& rig, const std::string& path, bool binary = true);

}  // namespace myoface::render
