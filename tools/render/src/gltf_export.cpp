#include "myoface/render/gltf_export.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <sstream>
#include <string>

#include <tiny_gltf.h>

#include "myoface/runtime/deformer.h"
#include "myoface/runtime/muscle_kernels.h"
#include "myoface/runtime/whole_file.h"

namespace myoface::render {
namespace {

// The material: a matte skin tone (no texture), two-sided because imported rigs (the
// Waters face) mix triangle windings.
constexpr double kSkinColour[4] = {0.80, 0.60, 0.50, 1.0};
constexpr double kSkinRoughness = 0.6;
// The normal given to a vertex on no triangle (glTF requires unit normals).
constexpr float kLooseVertexNormal[3] = {0.0f, 0.0f, 1.0f};

// Appends `bytes` to the buffer (4-byte aligned) and adds a view + accessor for them.
int AddAccessor(tinygltf::Model* model, const void* data, size_t bytes, int component, int type,
                size_t count, int target, const std::vector<double>& min = {},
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

int AddVec3(tinygltf::Model* model, const std::vector<float>& xyz, bool with_bounds) {
  std::vector<double> lo(3, 0.0), hi(3, 0.0);
  if (with_bounds && !xyz.empty()) {
    for (int a = 0; a < 3; ++a) lo[a] = hi[a] = xyz[a];
    for (size_t i = 0; i < xyz.size(); ++i) {
      lo[i % 3] = std::min<double>(lo[i % 3], xyz[i]);
      hi[i % 3] = std::max<double>(hi[i % 3], xyz[i]);
    }
  }
  return AddAccessor(model, xyz.data(), xyz.size() * 4, TINYGLTF_COMPONENT_TYPE_FLOAT,
                     TINYGLTF_TYPE_VEC3, xyz.size() / 3, TINYGLTF_TARGET_ARRAY_BUFFER,
                     with_bounds ? lo : std::vector<double>{},
                     with_bounds ? hi : std::vector<double>{});
}

// A deformer over `rig` with its own arena, posing one muscle at a time.
class SingleMusclePoser {
 public:
  Status Init(const Rig& rig) {
    rig_ = &rig;
    buffer_.resize(Deformer::ArenaBytes(rig));
    arena_ = std::make_unique<Arena>(buffer_.data(), buffer_.size());
    c_.assign(static_cast<size_t>(rig.num_muscles()), 0.0f);
    return deformer_.Init(rig, arena_.get());
  }
  // Pose of muscle i at contraction c: positions and unit normals (loose vertices get
  // kLooseVertexNormal).
  Status Pose(int i, float c, std::vector<float>* xyz, std::vector<float>* normals) {
    const size_t n = static_cast<size_t>(rig_->num_vertices()) * 3;
    xyz->resize(n);
    normals->resize(n);
    std::fill(c_.begin(), c_.end(), 0.0f);
    if (i >= 0) c_[static_cast<size_t>(i)] = c;
    MYOFACE_RETURN_IF_ERROR(deformer_.Deform(c_.data(), xyz->data(), normals->data()));
    for (size_t v = 0; v < n; v += 3) {
      float* nv = normals->data() + v;
      if (nv[0] == 0.0f && nv[1] == 0.0f && nv[2] == 0.0f) {
        std::copy(kLooseVertexNormal, kLooseVertexNormal + 3, nv);
      }
    }
    return Status::Ok();
  }

 private:
  const Rig* rig_ = nullptr;
  std::vector<unsigned char> buffer_;
  std::unique_ptr<Arena> arena_;
  Deformer deformer_;
  std::vector<float> c_;
};

// Fits the morph targets of a rotation: for samples t over [t_lo, 1] the exact deltas
// d(t) of positions and normals are least-squares approximated by sum_k t^k T_k,
// k = 1..power (no constant term, so t = 0 is exact). The basis depends on t only, so one
// power x power normal matrix serves every coordinate. Returns the largest position error
// over the samples in *max_error (mm).
Status FitPowers(const Rig& rig, int i, int power, SingleMusclePoser* poser,
                 std::vector<std::vector<float>>* pos, std::vector<std::vector<float>>* nrm,
                 double* max_error) {
  const RigMuscle& m = rig.muscle(i);
  const float far = MuscleFarBound(m);
  const float near = far == m.range_hi ? m.range_lo : m.range_hi;
  const double t_lo = std::min(0.0, static_cast<double>(near) / far);
  std::vector<float> x0, n0, x, n;
  MYOFACE_RETURN_IF_ERROR(poser->Pose(-1, 0.0f, &x0, &n0));
  const size_t len = x0.size();
  double gram[kGltfMaxPower][kGltfMaxPower] = {};
  std::vector<double> rhs_p(static_cast<size_t>(power) * len, 0.0), rhs_n(rhs_p.size(), 0.0);
  std::vector<double> ts;
  std::vector<std::vector<float>> dx;
  for (int s = 0; s < kGltfFitSamples; ++s) {
    const double t = t_lo + (1.0 - t_lo) * (s + 0.5) / kGltfFitSamples;
    MYOFACE_RETURN_IF_ERROR(poser->Pose(i, static_cast<float>(t * far), &x, &n));
    double tk[kGltfMaxPower];
    for (int a = 0; a < power; ++a) tk[a] = std::pow(t, a + 1);
    for (int a = 0; a < power; ++a) {
      for (int b = 0; b < power; ++b) gram[a][b] += tk[a] * tk[b];
      double* rp = rhs_p.data() + static_cast<size_t>(a) * len;
      double* rn = rhs_n.data() + static_cast<size_t>(a) * len;
      for (size_t k = 0; k < len; ++k) {
        rp[k] += tk[a] * (double(x[k]) - x0[k]);
        rn[k] += tk[a] * (double(n[k]) - n0[k]);
      }
    }
    ts.push_back(t);
    dx.emplace_back(len);
    for (size_t k = 0; k < len; ++k) dx.back()[k] = x[k] - x0[k];
  }
  // Gauss-Jordan on the small symmetric positive definite normal matrix: inverse rows.
  double inv[kGltfMaxPower][kGltfMaxPower] = {};
  for (int a = 0; a < power; ++a) inv[a][a] = 1.0;
  for (int col = 0; col < power; ++col) {
    const double pivot = gram[col][col];
    for (int b = 0; b < power; ++b) {
      gram[col][b] /= pivot;
      inv[col][b] /= pivot;
    }
    for (int r = 0; r < power; ++r) {
      if (r == col) continue;
      const double f = gram[r][col];
      for (int b = 0; b < power; ++b) {
        gram[r][b] -= f * gram[col][b];
        inv[r][b] -= f * inv[col][b];
      }
    }
  }
  pos->assign(static_cast<size_t>(power), std::vector<float>(len, 0.0f));
  nrm->assign(static_cast<size_t>(power), std::vector<float>(len, 0.0f));
  for (int a = 0; a < power; ++a) {
    for (size_t k = 0; k < len; ++k) {
      double p = 0, q = 0;
      for (int b = 0; b < power; ++b) {
        p += inv[a][b] * rhs_p[static_cast<size_t>(b) * len + k];
        q += inv[a][b] * rhs_n[static_cast<size_t>(b) * len + k];
      }
      (*pos)[static_cast<size_t>(a)][k] = static_cast<float>(p);
      (*nrm)[static_cast<size_t>(a)][k] = static_cast<float>(q);
    }
  }
  *max_error = 0.0;
  for (size_t s = 0; s < ts.size(); ++s) {
    for (size_t v = 0; v < len; v += 3) {
      double e2 = 0;
      for (size_t ax = 0; ax < 3; ++ax) {
        double fit = 0;
        for (int a = 0; a < power; ++a) {
          fit += std::pow(ts[s], a + 1) * (*pos)[static_cast<size_t>(a)][v + ax];
        }
        e2 += (fit - dx[s][v + ax]) * (fit - dx[s][v + ax]);
      }
      *max_error = std::max(*max_error, std::sqrt(e2));
    }
  }
  return Status::Ok();
}

// The targets of muscle i: pos[k], nrm[k] are driven by weight t^(k+1).
Status Targets(const Rig& rig, int i, SingleMusclePoser* poser,
               std::vector<std::vector<float>>* pos, std::vector<std::vector<float>>* nrm) {
  if (i < 0 || i >= rig.num_muscles()) {
    return Status::Error(StatusCode::kInvalidArgument, "gltf: muscle %d of %d", i,
                         rig.num_muscles());
  }
  const RigMuscle& m = rig.muscle(i);
  if (m.params.kind == MuscleKind::kRotation) {
    double error = 0.0;
    for (int power = 2; power <= kGltfMaxPower; ++power) {
      MYOFACE_RETURN_IF_ERROR(FitPowers(rig, i, power, poser, pos, nrm, &error));
      if (error <= kGltfFitToleranceMm) return Status::Ok();
    }
    return Status::Error(StatusCode::kInvalidArgument,
                         "gltf: %s: %d morph targets stay %.3f mm off the rotation (limit %.3f)",
                         m.name, kGltfMaxPower, error, kGltfFitToleranceMm);
  }
  const float far = MuscleFarBound(m);
  const uint32_t nv = rig.num_vertices();
  pos->assign(1, std::vector<float>(static_cast<size_t>(nv) * 3, 0.0f));
  uint32_t n = 0;
  const InfluenceEntry* e = rig.influence(i, &n);
  for (uint32_t k = 0; k < n; ++k) {
    for (int a = 0; a < 3; ++a) (*pos)[0][3 * e[k].vertex + a] = far * e[k].d[a];
  }
  std::vector<float> x0, n0, x1, n1;
  MYOFACE_RETURN_IF_ERROR(poser->Pose(-1, 0.0f, &x0, &n0));
  MYOFACE_RETURN_IF_ERROR(poser->Pose(i, far, &x1, &n1));
  nrm->assign(1, std::vector<float>(n0.size()));
  for (size_t k = 0; k < n0.size(); ++k) (*nrm)[0][k] = n1[k] - n0[k];
  return Status::Ok();
}

// A float as the shortest decimal that reads back as it (range -0.3f is written -0.3, not
// -0.30000001192092896), so the extras show the rig's own numbers.
tinygltf::Value Number(float v) {
  char text[32];
  for (int digits = 6; digits < 9; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, static_cast<double>(v));
    if (std::strtof(text, nullptr) == v) return tinygltf::Value(std::strtod(text, nullptr));
  }
  return tinygltf::Value(static_cast<double>(v));
}

}  // namespace

Status MuscleMorphTargets(const Rig& rig, int i, std::vector<std::vector<float>>* targets) {
  SingleMusclePoser poser;
  MYOFACE_RETURN_IF_ERROR(poser.Init(rig));
  std::vector<std::vector<float>> normals;
  return Targets(rig, i, &poser, targets, &normals);
}

Status ExportGltf(const Rig& rig, const std::string& path, bool binary) {
  SingleMusclePoser poser;
  MYOFACE_RETURN_IF_ERROR(poser.Init(rig));
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "myoface export-gltf";
  model.buffers.resize(1);
  std::vector<float> pos, normals;
  MYOFACE_RETURN_IF_ERROR(poser.Pose(-1, 0.0f, &pos, &normals));
  std::copy(rig.neutral_xyz(), rig.neutral_xyz() + pos.size(), pos.begin());
  tinygltf::Primitive prim;
  prim.attributes["POSITION"] = AddVec3(&model, pos, true);
  prim.attributes["NORMAL"] = AddVec3(&model, normals, false);
  prim.indices = AddAccessor(&model, rig.triangles(), size_t{rig.num_triangles()} * 12,
                             TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                             size_t{rig.num_triangles()} * 3, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.material = 0;

  tinygltf::Value::Array names, muscles;
  tinygltf::Mesh mesh;
  mesh.name = rig.name();
  for (int i = 0; i < rig.num_muscles(); ++i) {
    const RigMuscle& m = rig.muscle(i);
    std::vector<std::vector<float>> pt, nt;
    MYOFACE_RETURN_IF_ERROR(Targets(rig, i, &poser, &pt, &nt));
    tinygltf::Value::Object info;
    info["name"] = tinygltf::Value(std::string(m.name));
    info["kind"] = tinygltf::Value(std::string(MuscleKindName(m.params.kind)));
    info["range"] = tinygltf::Value(tinygltf::Value::Array{Number(m.range_lo), Number(m.range_hi)});
    info["far"] = Number(MuscleFarBound(m));
    tinygltf::Value::Array indices;
    for (size_t k = 0; k < pt.size(); ++k) {
      indices.emplace_back(static_cast<int>(prim.targets.size()));
      prim.targets.push_back(
          {{"POSITION", AddVec3(&model, pt[k], true)}, {"NORMAL", AddVec3(&model, nt[k], false)}});
      names.emplace_back(k == 0 ? std::string(m.name)
                                : std::string(m.name) + ".t" + std::to_string(k + 1));
      mesh.weights.push_back(0.0);
    }
    info["targets"] = tinygltf::Value(indices);
    muscles.emplace_back(info);
  }
  mesh.primitives.push_back(prim);
  tinygltf::Value::Object myoface;
  myoface["units"] = tinygltf::Value(std::string(rig.units()));
  myoface["weightRule"] = tinygltf::Value(
      std::string("muscle at contraction c: weights[targets[k]] = (c / far)^(k + 1)"));
  myoface["muscles"] = tinygltf::Value(muscles);
  tinygltf::Value::Object extras;
  extras["targetNames"] = tinygltf::Value(names);
  extras["myoface"] = tinygltf::Value(myoface);
  mesh.extras = tinygltf::Value(extras);
  model.meshes.push_back(mesh);

  tinygltf::Material skin;
  skin.name = "skin";
  skin.pbrMetallicRoughness.baseColorFactor.assign(kSkinColour, kSkinColour + 4);
  skin.pbrMetallicRoughness.metallicFactor = 0.0;
  skin.pbrMetallicRoughness.roughnessFactor = kSkinRoughness;
  skin.doubleSided = true;
  model.materials.push_back(skin);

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
  // To memory, then whole or not at all: tinygltf's file writer does not check its writes
  // (a full disk left a truncated file and "wrote ...").
  std::ostringstream stream;
  if (!io.WriteGltfSceneToStream(&model, stream, /*prettyPrint=*/!binary, binary)) {
    return Status::Error(StatusCode::kInternal, "gltf: cannot encode %s", path.c_str());
  }
  const std::string bytes = stream.str();
  Status st = WriteWholeFile(path, bytes.data(), bytes.size());
  if (!st.ok()) return Status::Error(st.code(), "gltf: %s", st.message());
  return Status::Ok();
}

}  // namespace myoface::render
