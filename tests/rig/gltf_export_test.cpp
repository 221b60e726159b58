// glTF export: the file loads back with tinygltf, with one mesh, the rig's vertex and
// triangle counts, one morph target per muscle named by muscle, and target displacements
// equal to the influence tables (rotations: the chord to the top of their range).
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <tiny_gltf.h>
#include <unistd.h>

#include "myoface/render/gltf_export.h"
#include "myoface/rigc/rig_file.h"

namespace {

using namespace myoface;

// Reads a float VEC3 / uint scalar accessor into a vector.
template <typename T>
std::vector<T> ReadAccessor(const tinygltf::Model& m, int index, int components) {
  const tinygltf::Accessor& a = m.accessors[index];
  const tinygltf::BufferView& v = m.bufferViews[a.bufferView];
  const unsigned char* p = m.buffers[v.buffer].data.data() + v.byteOffset + a.byteOffset;
  std::vector<T> out(a.count * components);
  std::memcpy(out.data(), p, out.size() * sizeof(T));
  return out;
}

TEST(GltfExport, DefaultRigRoundTripsThroughTinygltf) {
  rigc::LoadedRig loaded;
  Status st = rigc::LoadRigFile(std::string(MYOFACE_SOURCE_DIR) + "/models/default/rig.json", &loaded);
  ASSERT_TRUE(st.ok()) << st.message();
  const Rig& rig = *loaded.rig();
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("myoface_gltf_" + std::to_string(::getpid()) + ".glb")).string();
  st = render::ExportGltf(rig, path, true);
  ASSERT_TRUE(st.ok()) << st.message();

  tinygltf::Model model;
  tinygltf::TinyGLTF io;
  std::string err, warn;
  ASSERT_TRUE(io.LoadBinaryFromFile(&model, &err, &warn, path)) << err;
  std::filesystem::remove(path);
  ASSERT_EQ(model.meshes.size(), 1u);
  ASSERT_EQ(model.meshes[0].primitives.size(), 1u);
  const tinygltf::Primitive& prim = model.meshes[0].primitives[0];
  const int pos = prim.attributes.at("POSITION");
  EXPECT_EQ(model.accessors[pos].count, rig.num_vertices());
  EXPECT_EQ(model.accessors[prim.indices].count, size_t{rig.num_triangles()} * 3);
  const std::vector<float> x = ReadAccessor<float>(model, pos, 3);
  for (size_t i = 0; i < x.size(); ++i) ASSERT_EQ(x[i], rig.neutral_xyz()[i]);
  const std::vector<uint32_t> idx = ReadAccessor<uint32_t>(model, prim.indices, 1);
  for (size_t i = 0; i < idx.size(); ++i) ASSERT_EQ(idx[i], rig.triangles()[i]);

  ASSERT_EQ(prim.targets.size(), static_cast<size_t>(rig.num_muscles()));
  const tinygltf::Value& names = model.meshes[0].extras.Get("targetNames");
  ASSERT_TRUE(names.IsArray());
  ASSERT_EQ(names.ArrayLen(), static_cast<size_t>(rig.num_muscles()));
  for (int i = 0; i < rig.num_muscles(); ++i) {
    EXPECT_EQ(names.Get(i).Get<std::string>(), rig.muscle(i).name);
    const std::vector<float> d = ReadAccessor<float>(model, prim.targets[i].at("POSITION"), 3);
    ASSERT_EQ(d.size(), size_t{rig.num_vertices()} * 3);
    std::vector<float> want(d.size(), 0.0f);
    const RigMuscle& m = rig.muscle(i);
    if (m.params.kind != MuscleKind::kRotation) {
      uint32_t n = 0;
      const InfluenceEntry* e = rig.influence(i, &n);
      for (uint32_t k = 0; k < n; ++k) {
        for (int a = 0; a < 3; ++a) want[3 * e[k].vertex + a] = e[k].d[a];
      }
      for (size_t k = 0; k < d.size(); ++k) ASSERT_EQ(d[k], want[k]) << m.name << " entry " << k;
    } else {
      // Independent Rodrigues in double: rotate by hi * deg * w about the unit axis.
      uint32_t n = 0;
      const VertexWeight* w = rig.rotation_weights(i, &n);
      double ax[3] = {m.params.axis[0], m.params.axis[1], m.params.axis[2]};
      const double len = std::sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
      for (double& a : ax) a /= len;
      for (uint32_t k = 0; k < n; ++k) {
        const double t = m.range_hi * m.params.degrees_per_unit * w[k].weight * M_PI / 180.0;
        const float* p = rig.neutral_xyz() + 3 * w[k].vertex;
        const double v[3] = {p[0] - m.params.pivot[0], p[1] - m.params.pivot[1], p[2] - m.params.pivot[2]};
        const double kv[3] = {ax[1] * v[2] - ax[2] * v[1], ax[2] * v[0] - ax[0] * v[2], ax[0] * v[1] - ax[1] * v[0]};
        const double kd = ax[0] * v[0] + ax[1] * v[1] + ax[2] * v[2];
        for (int a = 0; a < 3; ++a) {
          const double r = v[a] * std::cos(t) + kv[a] * std::sin(t) + ax[a] * kd * (1 - std::cos(t));
          want[3 * w[k].vertex + a] = static_cast<float>((r - v[a]) / m.range_hi);
        }
      }
      double max_err = 0;
      for (size_t k = 0; k < d.size(); ++k) max_err = std::max(max_err, std::fabs(double(d[k]) - want[k]));
      EXPECT_LT(max_err, 2e-3) << m.name;
      EXPECT_GT(n, 0u) << m.name;
    }
  }
}

}  // namespace
