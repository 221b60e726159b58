// The software rasteriser: exact pixels for known scenes (a triangle, a cube), depth
// ordering, and rendering the default rig without error.
#include <array>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "myoface/render/rasterizer.h"
#include "myoface/render/rig_render.h"
#include "myoface/rigc/rig_file.h"

namespace {

using namespace myoface;
using namespace myoface::render;

// Independent inside test: strict, pixel centres never lie on an edge in these scenes.
bool Inside(double px, double py, const std::array<double, 2>* p, int n) {
  int pos = 0, neg = 0;
  for (int i = 0; i < n; ++i) {
    const auto& a = p[i];
    const auto& b = p[(i + 1) % n];
    const double c = (b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0]);
    (c > 0 ? pos : neg) += 1;
  }
  return pos == n || neg == n;
}

TEST(Rasterizer, SingleTriangleExactPixels) {
  // A triangle in model units, scale 10 px/unit, origin at (3.3, 36.7): screen vertices
  // (8.3, 31.7), (28.3, 26.7), (13.3, 6.7) — chosen so no pixel centre is on an edge.
  const float xyz[] = {0.5f, 0.5f, 0.0f, 2.5f, 1.0f, 0.0f, 1.0f, 3.0f, 0.0f};
  const uint32_t tri[] = {0, 1, 2};
  const float rgb[] = {1, 0, 0, 1, 0, 0, 1, 0, 0};
  View view;
  view.scale = 10;
  view.cx = 3.3;
  view.cy = 36.7;
  ShadeOptions opt;
  opt.shading = false;
  opt.background = {0, 0, 255};
  RgbImage img;
  img.Reset(40, 40, {0, 0, 0});
  Rasterizer r;
  ASSERT_TRUE(r.DrawMesh(xyz, 3, tri, 1, rgb, view, opt, &img).ok());
  const std::array<double, 2> s[3] = {{8.3, 31.7}, {28.3, 26.7}, {13.3, 6.7}};
  int covered = 0;
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 40; ++x) {
      const bool in = Inside(x + 0.5, y + 0.5, s, 3);
      covered += in;
      const uint8_t* px = img.At(x, y);
      const std::array<uint8_t, 3> want =
          in ? std::array<uint8_t, 3>{255, 0, 0} : std::array<uint8_t, 3>{0, 0, 255};
      ASSERT_EQ(px[0], want[0]) << x << "," << y;
      ASSERT_EQ(px[1], want[1]) << x << "," << y;
      ASSERT_EQ(px[2], want[2]) << x << "," << y;
    }
  }
  // Area of the triangle is 225 px^2; the pixel count is close to it.
  EXPECT_NEAR(covered, 225, 12);
}

TEST(Rasterizer, SharedEdgeCoversEachPixelExactlyOnce) {
  // Two triangles of a square whose diagonal passes through pixel centres: the top-left
  // rule gives each pixel to exactly one of them, so the union has no gaps or overlaps.
  const float xyz[] = {0, 0, 0, 8, 0, 0, 8, 8, 0, 0, 8, 0};
  const uint32_t tris[] = {0, 1, 2, 0, 2, 3};
  const float rgb[] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
  View view;
  view.scale = 1;
  view.cx = 1;
  view.cy = 9;
  ShadeOptions opt;
  opt.shading = false;
  opt.background = {0, 0, 0};
  RgbImage img;
  img.Reset(10, 10, {0, 0, 0});
  Rasterizer r;
  ASSERT_TRUE(r.DrawMesh(xyz, 4, tris, 2, rgb, view, opt, &img).ok());
  int lit = 0;
  for (int y = 0; y < 10; ++y) {
    for (int x = 0; x < 10; ++x) lit += img.At(x, y)[0] == 255;
  }
  EXPECT_EQ(lit, 64);  // the 8x8 square, pixel x 1..8, y 1..8
  EXPECT_EQ(img.At(1, 1)[0], 255);
  EXPECT_EQ(img.At(8, 8)[0], 255);
  EXPECT_EQ(img.At(0, 0)[0], 0);
  EXPECT_EQ(img.At(9, 9)[0], 0);
}

TEST(Rasterizer, NearerSurfaceWinsWhateverTheDrawOrder) {
  const float xyz[] = {0, 0, 1,  4, 0, 1,  0, 4, 1,    // near (z = 1), red
                       0, 0, -1, 4, 0, -1, 0, 4, -1};  // far, green
  const float rgb[] = {1, 0, 0, 1, 0, 0, 1, 0, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0};
  View view;
  view.scale = 4;
  view.cx = 2.2;
  view.cy = 18.1;
  ShadeOptions opt;
  opt.shading = false;
  for (const auto& order :
       {std::array<uint32_t, 6>{0, 1, 2, 3, 4, 5}, std::array<uint32_t, 6>{3, 4, 5, 0, 1, 2}}) {
    RgbImage img;
    img.Reset(20, 20, {0, 0, 0});
    Rasterizer r;
    ASSERT_TRUE(r.DrawMesh(xyz, 6, order.data(), 2, rgb, view, opt, &img).ok());
    EXPECT_EQ(img.At(5, 12)[0], 255);
    EXPECT_EQ(img.At(5, 12)[1], 0);
  }
}

TEST(Rasterizer, LambertCubeExactPixels) {
  // A cube with flat faces (24 vertices, normals per face), turned by yaw -30 degrees:
  // the front face (+z, camera normal z = cos 30) and the +x face (camera normal
  // z = sin 30) are visible; the others are hidden by the z-buffer or edge-on. Light along +z
  // (camera): intensity = ambient + diffuse * |n.z|, each face a constant colour.
  std::vector<float> xyz;
  std::vector<uint32_t> tris;
  const int faces[6][4][3] = {{{-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}},       // +z
                              {{1, -1, -1}, {-1, -1, -1}, {-1, 1, -1}, {1, 1, -1}},   // -z
                              {{1, -1, 1}, {1, -1, -1}, {1, 1, -1}, {1, 1, 1}},       // +x
                              {{-1, -1, -1}, {-1, -1, 1}, {-1, 1, 1}, {-1, 1, -1}},   // -x
                              {{-1, 1, 1}, {1, 1, 1}, {1, 1, -1}, {-1, 1, -1}},       // +y
                              {{-1, -1, -1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, 1}}};  // -y
  for (const auto& f : faces) {
    const uint32_t b = static_cast<uint32_t>(xyz.size() / 3);
    for (const auto& v : f) xyz.insert(xyz.end(), {float(v[0]), float(v[1]), float(v[2])});
    tris.insert(tris.end(), {b, b + 1, b + 2, b, b + 2, b + 3});
  }
  std::vector<float> rgb(xyz.size(), 1.0f);
  View view;
  view.yaw_deg = -30;
  view.scale = 20.3;
  view.cx = 50.17;
  view.cy = 50.23;
  ShadeOptions opt;
  opt.ambient = 0.2f;
  opt.diffuse = 0.8f;
  opt.background = {0, 0, 0};
  RgbImage img;
  img.Reset(100, 100, {0, 0, 0});
  Rasterizer r;
  ASSERT_TRUE(r.DrawMesh(xyz.data(), xyz.size() / 3, tris.data(), tris.size() / 3, rgb.data(), view,
                         opt, &img)
                  .ok());
  // Independent projection: camera x = cos(yaw) x + sin(yaw) z, y unchanged.
  const double c = std::cos(-30 * M_PI / 180), s = std::sin(-30 * M_PI / 180);
  auto proj = [&](double x, double y, double z) {
    return std::array<double, 2>{50.17 + 20.3 * (c * x + s * z), 50.23 - 20.3 * y};
  };
  const std::array<double, 2> front[4] = {proj(-1, -1, 1), proj(1, -1, 1), proj(1, 1, 1),
                                          proj(-1, 1, 1)};
  const std::array<double, 2> left[4] = {proj(1, -1, 1), proj(1, -1, -1), proj(1, 1, -1),
                                         proj(1, 1, 1)};
  // Camera-space normals: front (0,0,1) -> z = cos(yaw); +x (1,0,0) -> z = -sin(yaw).
  const uint8_t front_v = static_cast<uint8_t>(std::lround((0.2 + 0.8 * std::fabs(c)) * 255));
  const uint8_t left_v = static_cast<uint8_t>(std::lround((0.2 + 0.8 * std::fabs(s)) * 255));
  ASSERT_NE(front_v, left_v);
  int nf = 0, nl = 0;
  for (int y = 0; y < 100; ++y) {
    for (int x = 0; x < 100; ++x) {
      const bool in_f = Inside(x + 0.5, y + 0.5, front, 4);
      const bool in_l = Inside(x + 0.5, y + 0.5, left, 4);
      ASSERT_FALSE(in_f && in_l);
      const uint8_t want = in_f ? front_v : (in_l ? left_v : 0);
      nf += in_f;
      nl += in_l;
      ASSERT_EQ(img.At(x, y)[0], want) << x << "," << y;
      ASSERT_EQ(img.At(x, y)[1], want) << x << "," << y;
    }
  }
  EXPECT_GT(nf, 1000);
  EXPECT_GT(nl, 300);
}

TEST(Rasterizer, RejectsBadInput) {
  const float xyz[] = {0, 0, 0, 1, 0, 0, NAN, 1, 0};
  const uint32_t tri[] = {0, 1, 2};
  const uint32_t bad[] = {0, 1, 7};
  RgbImage img;
  img.Reset(8, 8, {0, 0, 0});
  Rasterizer r;
  EXPECT_FALSE(r.DrawMesh(xyz, 3, tri, 1, nullptr, View(), ShadeOptions(), &img).ok());
  const float ok[] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  EXPECT_FALSE(r.DrawMesh(ok, 3, bad, 1, nullptr, View(), ShadeOptions(), &img).ok());
}

TEST(RigRender, RendersTheDefaultRigAndWritesPng) {
  rigc::LoadedRig loaded;
  const Status st =
      rigc::LoadRigFile(std::string(MYOFACE_SOURCE_DIR) + "/models/default/rig.json", &loaded);
  ASSERT_TRUE(st.ok()) << st.message();
  const Rig& rig = *loaded.rig();
  RigRenderOptions o;
  o.width = o.height = 160;
  RgbImage img;
  const int e = rig.FindExpression("happiness");
  ASSERT_GE(e, 0);
  ASSERT_TRUE(RenderRig(rig, rig.expression_contractions(e), o, &img).ok());
  int drawn = 0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const uint8_t* p = img.At(x, y);
      drawn += !(p[0] == 255 && p[1] == 255 && p[2] == 255);
    }
  }
  EXPECT_GT(drawn, 160 * 160 / 3);
  // The face centre (nose) is skin: red above blue.
  const uint8_t* c = img.At(80, 80);
  EXPECT_GT(c[0], c[2]);
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("myoface_render_" + std::to_string(::getpid()) + ".png"))
                               .string();
  ASSERT_TRUE(WritePng(img, path).ok());
  EXPECT_GT(std::filesystem::file_size(path), 1000u);
  std::filesystem::remove(path);
  // With every overlay, and turned.
  o.wireframe = o.muscles = o.feature_points = true;
  o.yaw_deg = 30;
  o.pitch_deg = -10;
  RgbImage over;
  ASSERT_TRUE(RenderRig(rig, rig.expression_contractions(e), o, &over).ok());
  EXPECT_NE(over.rgb, img.rgb);
  // Contact sheet of two expressions: two tiles side by side plus a label row.
  RgbImage sheet;
  ASSERT_TRUE(
      RenderContactSheet(rig, {"neutral", "blink"}, 2, 96, RigRenderOptions(), &sheet).ok());
  EXPECT_EQ(sheet.width, 192);
  EXPECT_GT(sheet.height, 96);
  EXPECT_FALSE(RenderContactSheet(rig, {"no_such"}, 1, 96, RigRenderOptions(), &sheet).ok());
}

}  // namespace
