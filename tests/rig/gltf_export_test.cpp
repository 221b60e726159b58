// glTF export: the file loads back with tinygltf, with one mesh, the rig's vertex and
// triangle counts, unit vertex normals, a PBR material, and morph targets named in
// mesh.extras.targetNames whose weight 1 is the muscle's far bound: linear kinds are far
// times their influence table, rotations powers of t (t, t^2, maybe t^3) whose sum stays within 0.1
// mm of the exact rotation (an independent Rodrigues in double, and the runtime Deformer).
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
#include "myoface/runtime/deformer.h"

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

// Rotation muscle `m` applied alone at contraction c to vertex `p` with weight `w`,
// Rodrigues in double (written here, not the runtime's kernel).
void Rotate(const RigMuscle& m, double c, double w, const float* p, double out[3]) {
  double ax[3] = {m.params.axis[0], m.params.axis[1], m.params.axis[2]};
  const double len = std::sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
  for (double& a : ax) a /= len;
  const double t = c * m.params.degrees_per_unit * w * M_PI / 180.0;
  const double v[3] = {p[0] - m.params.pivot[0], p[1] - m.params.pivot[1],
                       p[2] - m.params.pivot[2]};
  const double kv[3] = {ax[1] * v[2] - ax[2] * v[1], ax[2] * v[0] - ax[0] * v[2],
                        ax[0] * v[1] - ax[1] * v[0]};
  const double kd = ax[0] * v[0] + ax[1] * v[1] + ax[2] * v[2];
  for (int a = 0; a < 3; ++a) {
    out[a] = m.params.pivot[a] + v[a] * std::cos(t) + kv[a] * std::sin(t) +
             ax[a] * kd * (1 - std::cos(t));
  }
}

class GltfExport : public ::testing::Test {
 protected:
  void SetUp() override {
    Status st =
        rigc::LoadRigFile(std::string(MYOFACE_SOURCE_DIR) + "/models/default/rig.json", &loaded_);
    ASSERT_TRUE(st.ok()) << st.message();
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("myoface_gltf_" + std::to_string(::getpid()) + ".glb"))
                                 .string();
    st = render::ExportGltf(rig(), path, true);
    ASSERT_TRUE(st.ok()) << st.message();
    tinygltf::TinyGLTF io;
    std::string err, warn;
    ASSERT_TRUE(io.LoadBinaryFromFile(&model_, &err, &warn, path)) << err;
    EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
    std::filesystem::remove(path);
    ASSERT_EQ(model_.meshes.size(), 1u);
    ASSERT_EQ(model_.meshes[0].primitives.size(), 1u);
  }
  const Rig& rig() const { return *loaded_.rig(); }
  const tinygltf::Primitive& prim() const { return model_.meshes[0].primitives[0]; }
  // Index of the target named `name` in targetNames, or -1.
  int Target(const std::string& name) const {
    const tinygltf::Value& names = model_.meshes[0].extras.Get("targetNames");
    for (size_t k = 0; k < names.ArrayLen(); ++k) {
      if (names.Get(static_cast<int>(k)).Get<std::string>() == name) return static_cast<int>(k);
    }
    return -1;
  }
  std::vector<float> TargetPositions(int k) const {
    return ReadAccessor<float>(model_, prim().targets[k].at("POSITION"), 3);
  }

  rigc::LoadedRig loaded_;
  tinygltf::Model model_;
};

TEST_F(GltfExport, MeshNormalsAndMaterial) {
  const int pos = prim().attributes.at("POSITION");
  EXPECT_EQ(model_.accessors[pos].count, rig().num_vertices());
  EXPECT_EQ(model_.accessors[prim().indices].count, size_t{rig().num_triangles()} * 3);
  const std::vector<float> x = ReadAccessor<float>(model_, pos, 3);
  for (size_t i = 0; i < x.size(); ++i) ASSERT_EQ(x[i], rig().neutral_xyz()[i]);
  const std::vector<uint32_t> idx = ReadAccessor<uint32_t>(model_, prim().indices, 1);
  for (size_t i = 0; i < idx.size(); ++i) ASSERT_EQ(idx[i], rig().triangles()[i]);

  // Normals: unit length, and on the face's front (+z faces the camera in the rig's
  // frame) the normal of the nose tip points forward.
  ASSERT_EQ(prim().attributes.count("NORMAL"), 1u);
  const std::vector<float> n = ReadAccessor<float>(model_, prim().attributes.at("NORMAL"), 3);
  ASSERT_EQ(n.size(), x.size());
  for (size_t v = 0; v < n.size(); v += 3) {
    ASSERT_NEAR(std::sqrt(n[v] * n[v] + n[v + 1] * n[v + 1] + n[v + 2] * n[v + 2]), 1.0, 1e-4);
  }
  size_t front = 0;
  for (size_t v = 3; v < x.size(); v += 3) {
    if (x[v + 2] > x[front + 2]) front = v;
  }
  EXPECT_GT(n[front + 2], 0.9f) << "normal of the most forward vertex";

  ASSERT_EQ(model_.materials.size(), 1u);
  ASSERT_EQ(prim().material, 0);
  EXPECT_EQ(model_.materials[0].pbrMetallicRoughness.metallicFactor, 0.0);
  EXPECT_GT(model_.materials[0].pbrMetallicRoughness.roughnessFactor, 0.0);
}

TEST_F(GltfExport, NamesRangesAndLinearTargetsAtTheFarBound) {
  const tinygltf::Value& extras = model_.meshes[0].extras;
  const tinygltf::Value& muscles = extras.Get("myoface").Get("muscles");
  ASSERT_EQ(muscles.ArrayLen(), static_cast<size_t>(rig().num_muscles()));
  int targets = 0;
  for (int i = 0; i < rig().num_muscles(); ++i) {
    const RigMuscle& m = rig().muscle(i);
    const tinygltf::Value& info = muscles.Get(i);
    EXPECT_EQ(info.Get("name").Get<std::string>(), m.name);
    // Written as the shortest decimal of the rig's float (-0.3, not -0.30000001...).
    EXPECT_EQ(static_cast<float>(info.Get("range").Get(0).GetNumberAsDouble()), m.range_lo);
    EXPECT_EQ(static_cast<float>(info.Get("range").Get(1).GetNumberAsDouble()), m.range_hi);
    // Every default range is [0 or below, hi] with |hi| the larger: weight 1 = hi, so a
    // slider that stops at 1 (Blender) reaches the whole range.
    EXPECT_EQ(info.Get("far").GetNumberAsDouble(), double{m.range_hi}) << m.name;
    const int k = Target(m.name);
    ASSERT_GE(k, 0) << m.name;
    const std::vector<float> d = TargetPositions(k);
    ASSERT_EQ(d.size(), size_t{rig().num_vertices()} * 3);
    const tinygltf::Value& indices = info.Get("targets");
    ASSERT_GE(indices.ArrayLen(), 1u);
    EXPECT_EQ(indices.Get(0).GetNumberAsInt(), k);
    if (m.params.kind == MuscleKind::kRotation) {
      // A rotation needs at least t and t^2 (a chord alone is 1.5 mm off for the jaw).
      ASSERT_GE(indices.ArrayLen(), 2u) << m.name;
      for (size_t p = 1; p < indices.ArrayLen(); ++p) {
        EXPECT_EQ(indices.Get(static_cast<int>(p)).GetNumberAsInt(),
                  Target(std::string(m.name) + ".t" + std::to_string(p + 1)));
      }
      targets += static_cast<int>(indices.ArrayLen());
      continue;
    }
    EXPECT_EQ(indices.ArrayLen(), 1u) << m.name;
    ++targets;
    std::vector<float> want(d.size(), 0.0f);
    uint32_t n = 0;
    const InfluenceEntry* e = rig().influence(i, &n);
    for (uint32_t j = 0; j < n; ++j) {
      for (int a = 0; a < 3; ++a) want[3 * e[j].vertex + a] = m.range_hi * e[j].d[a];
    }
    for (size_t j = 0; j < d.size(); ++j) ASSERT_EQ(d[j], want[j]) << m.name << " entry " << j;
  }
  EXPECT_EQ(prim().targets.size(), static_cast<size_t>(targets));
  EXPECT_EQ(model_.meshes[0].weights.size(), prim().targets.size());
}

TEST_F(GltfExport, RotationTargetsStayWithinATenthOfAMillimetre) {
  std::vector<unsigned char> buffer(Deformer::ArenaBytes(rig()));
  Arena arena(buffer.data(), buffer.size());
  Deformer deformer;
  ASSERT_TRUE(deformer.Init(rig(), &arena).ok());
  std::vector<float> c(static_cast<size_t>(rig().num_muscles()), 0.0f);
  std::vector<float> posed(size_t{rig().num_vertices()} * 3);
  const float* x0 = rig().neutral_xyz();
  for (int i = 0; i < rig().num_muscles(); ++i) {
    const RigMuscle& m = rig().muscle(i);
    if (m.params.kind != MuscleKind::kRotation) continue;
    // Targets <name>, <name>.t2, ... weighted by t, t^2, ...
    std::vector<std::vector<float>> powers;
    for (int p = 1;; ++p) {
      const int k = Target(p == 1 ? std::string(m.name) : m.name + (".t" + std::to_string(p)));
      if (k < 0) break;
      powers.push_back(TargetPositions(k));
    }
    ASSERT_GE(powers.size(), 2u) << m.name;
    uint32_t n = 0;
    const VertexWeight* w = rig().rotation_weights(i, &n);
    ASSERT_GT(n, 0u) << m.name;
    double worst_rodrigues = 0, worst_deformer = 0, worst_chord = 0;
    // 0.01 steps over the whole range (lo / hi to 1), off the exporter's fit samples.
    for (int s = static_cast<int>(std::lround(100 * m.range_lo / m.range_hi)); s <= 100; ++s) {
      const double t = s / 100.0;
      c[i] = static_cast<float>(t * m.range_hi);
      ASSERT_TRUE(deformer.Deform(c.data(), posed.data()).ok());
      for (uint32_t k = 0; k < n; ++k) {
        const uint32_t v = w[k].vertex;
        double exact[3];
        Rotate(m, c[i], w[k].weight, x0 + 3 * v, exact);
        double e_r = 0, e_d = 0, e_c = 0;
        for (int ax = 0; ax < 3; ++ax) {
          double morph = x0[3 * v + ax], full = 0, tp = 1;
          for (const std::vector<float>& d : powers) {
            tp *= t;
            morph += tp * d[3 * v + ax];
            full += d[3 * v + ax];
          }
          // The old export's chord: weight t of the full-range displacement.
          const double chord = x0[3 * v + ax] + t * full;
          e_r += (morph - exact[ax]) * (morph - exact[ax]);
          e_d += (morph - posed[3 * v + ax]) * (morph - posed[3 * v + ax]);
          e_c += (chord - exact[ax]) * (chord - exact[ax]);
        }
        worst_rodrigues = std::max(worst_rodrigues, std::sqrt(e_r));
        worst_deformer = std::max(worst_deformer, std::sqrt(e_d));
        worst_chord = std::max(worst_chord, std::sqrt(e_c));
      }
    }
    c[i] = 0.0f;
    EXPECT_LT(worst_rodrigues, 0.1) << m.name;
    EXPECT_LT(worst_deformer, 0.1) << m.name;
    std::printf("%-16s %zu targets, max error %.4f mm (Deformer %.4f mm), chord %.4f mm\n", m.name,
                powers.size(), worst_rodrigues, worst_deformer, worst_chord);
  }
}

}  // namespace
