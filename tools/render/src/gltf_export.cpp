#include "myoface/render/gltf_export.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <tiny_gltf.h>

#include "myoface/runtime/muscle_kernels.h"

namespace myoface::render {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Appends `bytes` to the buffer (4-byte aligned) and adds a view + accessor for them.
int AddAccessor(tinygltf::Model* model, const void* data, size_t bytes, int component,
                int type, size_t count, int target, const std::vector<double>& min = {},
                const std::vector<double>& max = {}) {
  auto& buf = model->buffers[0].data;
  while (buf.size() % 4) buf.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = buf.size();
  view.byteLength = bytes;
  view.target = target;
  const auto* p = static_cast<const unsigned char*>(data);
  buf.insert(buf.end(), p, p + bytes);
  model->bufferViews.push_back(view);
  tinygltf::Accessor acc;
  acc.bufferView = static_cast<int>(model->bufferViews.size()) - 1;
  acc.componentType = component;
  acc.type = type;
  acc.count = count;
  acc.minValues = min;
  acc.maxValues = max;
  model->accessors.push_back(acc);
  return static_cast<int>(model->accessors.size()) - 1;
}

void Bounds(const std::vector<float>& xyz, std::vector<double>* lo, std::vector<double>* hi) {
  lo->assign(3, 0.0);
  hi->assign(3, 0.0);
  if (xyz.empty()) return;
  for (int a = 0; a < 3; ++a) (*lo)[a] = (*hi)[a] = xyz[a];
  for (size_t i = 0; i < xyz.size(); ++i) {
    (*lo)[i % 3] = std::min<double>((*lo)[i % 3], xyz[i]);
    (*hi)[i % 3] = std::max<double>((*hi)[i % 3], xyz[i]);
  }
}

}  // namespace

Status MuscleMorphTarget(const Rig& rig, int i, std::vector<float>* d) {
  if (i < 0 || i >= rig.num_muscles()) {
    return Status::Error(StatusCode::kInvalidArgument, "gltf: muscle %d of %d", i,
                         rig.num_muscles());
  }
  const uint32_t nv = rig.num_vertices();
  d->assign(static_cast<size_t>(nv) * 3, 0.0f);
  const RigMuscle& m = rig.muscle(i);
  if (m.params.kind != MuscleKind::kRotation) {
    uint32_t n = 0;
    const InfluenceEntry* e = rig.influence(i, &n);
    for (uint32_t k = 0; k < n; ++k) {
      for (int a = 0; a < 3; ++a) (*d)[3 * e[k].vertex + a] = e[k].d[a];
    }
    return Status::Ok();
  }
  const float hi = m.range_hi != 0.0f ? m.range_hi : 1.0f;
  float axis[3] = {m.params.axis[0], m.params.axis[1], m.params.axis[2]};
  const float len = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
  for (float& a : axis) a /= len;
  uint32_t n = 0;
  const VertexWeight* w = rig.rotation_weights(i, &n);
  const float* x = rig.neutral_xyz();
  for (uint32_t k = 0; k < n; ++k) {
    const float angle = static_cast<float>(hi * m.params.degrees_per_unit * w[k].weight * kDeg);
    float out[3];
    RotatePoint(m.params.pivot, axis, angle, x + 3 * w[k].vertex, out);
    for (int a = 0; a < 3; ++a) (*d)[3 * w[k].vertex + a] = (out[a] - x[3 * w[k].vertex + a]) / hi;
  }
  return Status::Ok();
}

Status ExportGltf(const Rig& rig, const std::string& path, bool binary) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "myoface export-gltf";
  model.buffers.resize(1);
  const uint32_t nv = rig.num_vertices();
  std::vector<float> pos(rig.neutral_xyz(), rig.neutral_xyz() + static_cast<size_t>(nv) * 3);
  std::vector<double> lo, hi;
  Bounds(pos, &lo, &hi);
  const int pos_acc = AddAccessor(&model, pos.data(), pos.size() * 4, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                  TINYGLTF_TYPE_VEC3, nv, TINYGLTF_TARGET_ARRAY_BUFFER, lo, hi);
  const int idx_acc = AddAccessor(&model, rig.triangles(), size_t{rig.num_triangles()} * 12,
                                  TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                                  size_t{rig.num_triangles()} * 3,
                                  TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  tinygltf::Primitive prim;
  prim.attributes["POSITION"] = pos_acc;
  prim.indices = idx_acc;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Value::Array names;
  tinygltf::Mesh mesh;
  mesh.name = rig.name();
  for (int i = 0; i < rig.num_muscles(); ++i) {
    std::vector<float> d;
    MYOFACE_RETURN_IF_ERROR(MuscleMorphTarget(rig, i, &d));
    Bounds(d, &lo, &hi);
    const int acc = AddAccessor(&model, d.data(), d.size() * 4, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                TINYGLTF_TYPE_VEC3, nv, TINYGLTF_TARGET_ARRAY_BUFFER, lo, hi);
    prim.targets.push_back({{"POSITION", acc}});
    names.emplace_back(std::string(rig.muscle(i).name));
    mesh.weights.push_back(0.0);
  }
  mesh.primitives.push_back(prim);
  tinygltf::Value::Object extras;
  extras["targetNames"] = tinygltf::Value(names);
  mesh.extras = tinygltf::Value(extras);
  model.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = 0;
  node.name = rig.name();
  node.scale = {0.001, 0.001, 0.001};  // mm -> m
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  tinygltf::TinyGLTF io;
  if (!io.WriteGltfSceneToFile(&model, path, /*embedImages=*/true, /*embedBuffers=*/true,
                               /*prettyPrint=*/!binary, binary)) {
    return Status::Error(StatusCode::kIoError, "gltf: cannot write %s", path.c_str());
  }
  return Status::Ok();
}

}  // namespace myoface::render
