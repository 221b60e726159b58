#pragma once
// glTF 2.0 export of a rig (tinygltf): the neutral mesh plus one morph target per muscle,
// named by muscle (mesh.extras.targetNames), so Blender or three.js can play streamed
// contraction values directly as morph weights. Units: the rig's (mm), with a node scale
// of 0.001 so viewers see metres.
#include <string>
#include <vector>

#include "myoface/runtime/rig.h"
#include "myoface/solver/status.h"

namespace myoface::render {

/// The morph target of muscle `i`: per-vertex displacement for one unit of contraction
/// [num_vertices*3]. Linear kinds (linear, radial, geoface, sphincter) give exactly their
/// influence table. A rotation is not linear; it is linearised as the chord to its pose at
/// the top of its range: D = (pose(c = hi) - neutral) / hi, so morph weight = hi
/// reproduces that pose exactly (e.g. blink = 1 closes the lid, jaw = 1 fully open).
Status MuscleMorphTarget(const Rig& rig, int i, std::vector<float>* d);

/// Writes `rig` to `path` as glTF 2.0: binary .glb when `binary`, else .gltf with the
/// buffer embedded as a data URI.
Status ExportGltf(const Rig& rig, const std::string& path, bool binary = true);

}  // namespace myoface::render
