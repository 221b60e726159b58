#pragma once
// A small software rasteriser for looking at rigs: orthographic camera with yaw/pitch,
// z-buffer, Lambert lighting with Gouraud interpolation (two-sided, so meshes with mixed
// winding still render), optional wireframe, and 2D/3D overlays (lines, dots) for
// muscles and feature points. Host-side tool code: it allocates freely.
//
// Pixel rule: a pixel (i, j) is covered by a triangle when its centre (i + 0.5, j + 0.5)
// lies inside, with a top-left tie rule, so adjacent triangles never both (or neither)
// cover a pixel. Row 0 is the top of the image.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "myoface/core/status.h"

namespace myoface::render {

/// An 8-bit RGB image, rows top to bottom.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  ///< width * height * 3 bytes.

  /// Resizes and fills with one colour.
  void Reset(int w, int h, std::array<uint8_t, 3> fill);
  /// Pixel (x, y) as a pointer to its 3 bytes (no bounds check).
  uint8_t* At(int x, int y) { return &rgb[(static_cast<size_t>(y) * width + x) * 3]; }
  const uint8_t* At(int x, int y) const { return &rgb[(static_cast<size_t>(y) * width + x) * 3]; }
};

/// Writes `image` as a PNG file (stb_image_write).
/// ("-": standard output.)
Status WritePng(const RgbImage& image, const std::string& path);

/// Orthographic view: model points are rotated by yaw (about y) then pitch (about x), then
/// scaled and centred: u = cx + scale * x_cam, v = cy - scale * y_cam; larger z_cam is
/// nearer the viewer.
struct View {
  double yaw_deg = 0;     ///< Positive turns the face to its left (the viewer's right).
  double pitch_deg = 0;   ///< Positive tilts the face up.
  double scale = 1;       ///< Pixels per model unit.
  double cx = 0, cy = 0;  ///< Image position of the model origin, pixels.

  /// Camera-space coordinates of model point p.
  std::array<double, 3> ToCamera(const float p[3]) const;
  /// Image position (u, v) and depth of model point p.
  std::array<double, 3> Project(const float p[3]) const;
};

/// A view of `xyz` [n*3] with the given angles, scaled so the mesh fills `fill` of the
/// smaller image side and centred on its bounding box.
View FitView(const float* xyz, size_t n, int width, int height, double yaw_deg, double pitch_deg,
             double fill = 0.9);

/// What to draw and how.
struct ShadeOptions {
  std::array<uint8_t, 3> background = {255, 255, 255};
  std::array<float, 3> light_dir = {0.0f, 0.0f, 1.0f};  ///< Towards the light, camera space.
  float ambient = 0.25f;                                ///< Intensity with no direct light.
  float diffuse = 0.75f;   ///< Lambert weight; intensity = ambient + diffuse * |n . l|.
  bool shading = true;     ///< false: flat base colour, no lighting (exact-colour tests).
  bool wireframe = false;  ///< Draw visible triangle edges.
  std::array<uint8_t, 3> wire_color = {40, 40, 40};
};

/// Renders triangles `tris` [nt*3] of positions `xyz` [nv*3] into `image` (which must be
/// sized). `vertex_rgb` [nv*3] gives each vertex's base colour (0..1), or null for a
/// light grey. Clears the image and the depth buffer first.
class Rasterizer {
 public:
  /// Draws the mesh; fails if an index is out of range or a position is not finite.
  Status DrawMesh(const float* xyz, size_t nv, const uint32_t* tris, size_t nt,
                  const float* vertex_rgb, const View& view, const ShadeOptions& opt,
                  RgbImage* image);
  /// Draws a line between model points a and b on top of everything.
  void DrawLine(const float a[3], const float b[3], const View& view, std::array<uint8_t, 3> color,
                RgbImage* image) const;
  /// Draws a filled disc of `radius_px` at model point p on top of everything.
  void DrawDot(const float p[3], double radius_px, const View& view, std::array<uint8_t, 3> color,
               RgbImage* image) const;
  /// The depth buffer of the last DrawMesh (camera z, -inf where nothing was drawn).
  const std::vector<float>& depth() const { return depth_; }

 private:
  std::vector<float> depth_;
};

/// Draws a 2D line from (x0, y0) to (x1, y1) in pixel coordinates.
void DrawLine2D(double x0, double y0, double x1, double y1, std::array<uint8_t, 3> color,
                RgbImage* image);

/// Draws `text` (ASCII letters, digits, '_', '-', '.', space) with a built-in 5x7 font
/// at pixel (x, y) (top-left), `scale` pixels per font pixel.
void DrawText(const std::string& text, int x, int y, int scale, std::array<uint8_t, 3> color,
              RgbImage* image);

}  // namespace myoface::render
