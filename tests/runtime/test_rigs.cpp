#include "test_rigs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "myoface/runtime/rig_compiler.h"
#include "myoface/runtime/rig_loader.h"

namespace myoface::test {

RigSource MakeGridRig(int n, float step) {
  RigSource rig;
  rig.name = "grid";
  rig.units = "test";
  const float half = 0.5f * step * static_cast<float>(n - 1);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) rig.vertices.push_back({-half + step * i, -half + step * j, 0.0f});
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const uint32_t a = static_cast<uint32_t>(j * n + i), b = a + 1,
                     c = a + static_cast<uint32_t>(n), d = c + 1;
      rig.triangles.push_back({a, b, d});
      rig.triangles.push_back({a, d, c});
    }
  return rig;
}

uint32_t AddVertex(RigSource* rig, float x, float y, float z) {
  rig->vertices.push_back({x, y, z});
  return static_cast<uint32_t>(rig->vertices.size() - 1);
}

RigSource MakeAllKindsRig() {
  RigSource rig = MakeGridRig(21, 0.5f);
  rig.name = "all-kinds";
  const double kDeg = 3.14159265358979323846 / 180.0;

  MuscleSource lin;
  lin.name = "linear_L";
  lin.kind = MuscleKind::kLinear;
  lin.attachment = {-4.0f, 0.0f, 0.0f};
  lin.insertion = {2.0f, 0.0f, 0.0f};
  lin.zone_deg = 30.0f;
  lin.fall_start = 3.0f;
  lin.fall_end = 7.0f;
  lin.action_units = {12};
  lin.mirror_of = "geoface_R";
  // Zone border at D = 5: just inside and just outside the 30 degree cone; off-plane too.
  for (double deg : {29.9, 30.1})
    AddVertex(&rig, static_cast<float>(-4.0 + 5.0 * std::cos(deg * kDeg)),
              static_cast<float>(5.0 * std::sin(deg * kDeg)), 0.0f);
  AddVertex(&rig, -1.5f, 0.3f, 0.4f);
  rig.muscles.push_back(lin);

  MuscleSource geo;
  geo.name = "geoface_R";
  geo.kind = MuscleKind::kGeoface;
  geo.attachment = {4.0f, 1.0f, 1.0f};
  geo.insertion = {0.5f, -0.5f, 0.0f};
  geo.zone_deg = 40.0f;
  geo.fall_start = 2.0f;
  geo.fall_end = 6.0f;
  geo.action_units = {12, 6};
  geo.mirror_of = "linear_L";
  AddVertex(&rig, 4.0f, 1.0f, 1.0f);  // D = 0 exactly
  rig.muscles.push_back(geo);

  MuscleSource rad;
  rad.name = "radial";
  rad.kind = MuscleKind::kRadial;
  rad.attachment = {0.0f, 0.0f, 0.0f};
  rad.insertion = {0.0f, 0.0f, 1.0f};
  rad.radius = 2.5f;
  rad.group = "upper";
  rad.group_mode = GroupMode::kWeight;
  rig.muscles.push_back(rad);

  MuscleSource sph;
  sph.name = "sphincter";
  sph.kind = MuscleKind::kSphincter;
  sph.center = {1.0f, -1.0f, 0.0f};
  sph.axis_x = {1.0f, 0.2f, 0.0f};
  sph.normal = {0.0f, 0.0f, 1.0f};
  sph.semi_a = 3.0f;
  sph.semi_b = 1.5f;
  sph.group = "rim";
  sph.group_mode = GroupMode::kExclude;
  sph.action_units = {23};
  AddVertex(&rig, 1.0f, -1.0f, 0.7f);  // above the centre: in-plane offset 0
  rig.muscles.push_back(sph);

  MuscleSource rot;
  rot.name = "jaw";
  rot.kind = MuscleKind::kRotation;
  rot.pivot = {0.0f, 4.0f, -2.0f};
  rot.axis = {2.0f, 0.0f, 0.0f};  // not unit on purpose
  rot.degrees_per_unit = 25.0f;
  rot.group = "lower";
  rot.range_lo = 0.0f;
  rot.range_hi = 1.0f;
  rot.action_units = {26};
  rig.muscles.push_back(rot);

  MuscleSource blink;
  blink.name = "blink_L";
  blink.kind = MuscleKind::kLinear;
  blink.attachment = {3.0f, 3.0f, 1.0f};
  blink.insertion = {3.0f, 1.5f, 0.0f};
  blink.zone_deg = 50.0f;
  blink.fall_start = 1.0f;
  blink.fall_end = 3.0f;
  blink.range_lo = -0.5f;
  blink.range_hi = 1.5f;
  blink.action_units = {45};
  rig.muscles.push_back(blink);

  const int n = 21;
  VertexGroupSource upper{"upper", {}}, rim{"rim", {}}, lower{"lower", {}};
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const uint32_t v = static_cast<uint32_t>(j * n + i);
      const float y = rig.vertices[v][1];
      if (y >= 0.0f) upper.members.push_back({v, std::min(1.0f, 0.25f + 0.15f * y)});
      if (y < -0.2f) lower.members.push_back({v, std::min(1.0f, -0.2f * y)});
      if (i == 12) rim.members.push_back({v, 0.5f});
    }
  rig.groups = {upper, rim, lower};

  rig.feature_points = {
      {"nose", 220, 30, "9.3", true},         // centre of the grid
      {"mouth_left", 161, 48, "8.3", false},  // (2, -1.5): sphincter and jaw
      {"mouth_right", 190, 54, "8.4", false}, {"chin", 10, 8, "2.1", false},
      {"cheek", 250, -1, "", false},          {"lid", 330, 37, "", false},
  };
  rig.expressions = {
      {"neutral", {}},
      {"smile", {{"linear_L", 0.8f}, {"geoface_R", 0.6f}}},
      {"open", {{"jaw", 1.0f}, {"sphincter", 0.3f}}},
  };
  return rig;
}

RigSource MakeSyntheticFaceRig(int muscles, bool with_jaw, uint32_t seed) {
  RigSource rig = MakeGridRig(45, 120.0f / 44.0f);
  rig.name = "synthetic-face";
  rig.units = "mm";
  // Bend the sheet into a face-like dome (z towards the viewer).
  for (auto& v : rig.vertices) v[2] = 40.0f - (v[0] * v[0] + v[1] * v[1]) / 180.0f;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> pos(-45.0f, 45.0f), ang(0.0f, 6.2831853f), u01(0.0f, 1.0f);
  const auto surface = [](float x, float y) {
    return Vec3f{x, y, 40.0f - (x * x + y * y) / 180.0f};
  };
  for (int i = 0; i < muscles; ++i) {
    MuscleSource m;
    m.name = "m" + std::to_string(i);
    const float x = pos(rng), y = pos(rng), a = ang(rng);
    const int kind = i % 10;
    if (kind < 6) {  // linear / geoface: bone end behind the skin, pulling along the surface
      m.kind = kind < 4 ? MuscleKind::kLinear : MuscleKind::kGeoface;
      const Vec3f ins = surface(x, y);
      m.attachment = {x - 18.0f * std::cos(a), y - 18.0f * std::sin(a), ins[2] - 6.0f};
      m.insertion = ins;
      m.zone_deg = 35.0f + 20.0f * u01(rng);
      m.fall_start = 8.0f;
      m.fall_end = 28.0f + 8.0f * u01(rng);
    } else if (kind < 8) {
      m.kind = MuscleKind::kSphincter;
      m.center = surface(x, y);
      m.axis_x = {std::cos(a), std::sin(a), 0.0f};
      m.normal = {0.0f, 0.0f, 1.0f};
      m.semi_a = 14.0f + 6.0f * u01(rng);
      m.semi_b = 7.0f + 4.0f * u01(rng);
    } else {
      m.kind = MuscleKind::kRadial;
      m.attachment = surface(x, y);
      m.insertion = {m.attachment[0], m.attachment[1] + 2.0f, m.attachment[2] + 1.0f};
      m.radius = 12.0f + 5.0f * u01(rng);
    }
    rig.muscles.push_back(m);
  }
  if (with_jaw) {
    VertexGroupSource jaw{"jaw", {}};
    for (uint32_t v = 0; v < rig.vertices.size(); ++v) {
      const float y = rig.vertices[v][1];
      if (y < -20.0f) jaw.members.push_back({v, y < -30.0f ? 1.0f : (-20.0f - y) / 10.0f});
    }
    rig.groups.push_back(jaw);
    MuscleSource j;
    j.name = "jaw";
    j.kind = MuscleKind::kRotation;
    j.pivot = {0.0f, 10.0f, -40.0f};
    j.axis = {1.0f, 0.0f, 0.0f};
    j.degrees_per_unit = 20.0f;
    j.group = "jaw";
    j.action_units = {26};
    rig.muscles.push_back(j);
  }
  for (int k = 0; k < 68; ++k)
    rig.feature_points.push_back({"fp" + std::to_string(k),
                                  static_cast<uint32_t>((k * 29 + 300) % 2025), k, "",
                                  k >= 27 && k <= 35});
  return rig;
}

LoadedRig CompileAndLoad(const RigSource& src, std::size_t extra_arena) {
  LoadedRig out;
  Status st = CompileRig(src, &out.blob);
  if (!st.ok()) {
    ADD_FAILURE() << "CompileRig: " << st.message();
    return out;
  }
  std::size_t bytes = 0;
  st = RigArenaBytes(out.blob.data(), out.blob.size(), &bytes);
  if (!st.ok()) {
    ADD_FAILURE() << "RigArenaBytes: " << st.message();
    return out;
  }
  out.arena_buffer.resize(bytes + extra_arena);
  out.arena = std::make_unique<Arena>(out.arena_buffer.data(), out.arena_buffer.size());
  st = LoadRig(out.blob.data(), out.blob.size(), out.arena.get(), &out.rig);
  if (!st.ok()) ADD_FAILURE() << "LoadRig: " << st.message();
  return out;
}

}  // namespace myoface::test
