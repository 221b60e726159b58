// ShapePredictor: the ERT cascade of a compact landmark model, evaluated the way dlib's
// shape_predictor::operator() evaluates its own (dlib/image_processing/shape_predictor.h):
// per level, the least-squares similarity from the mean shape to the current shape places
// the level's feature pixels relative to their anchor landmarks; each tree walks its
// splits on differences of those pixels and adds its leaf (a shape delta) to the shape.
// The trees of one level read only that level's pixels, so their leaves may be summed in
// any order. Arithmetic follows dlib's types (float shape and offsets, double box
// transform, pixel positions rounded as dlib rounds them) so the result is dlib's up to the
// leaf quantisation. See shape_model.h.
#include <cmath>
#include <cstring>

#include "myoface/platform/input/shape_model.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#define MYOFACE_SHAPE_SSE2 1
#elif defined(__ARM_NEON)
#include <arm_neon.h>
#define MYOFACE_SHAPE_NEON 1
#endif

namespace myoface::platform {
namespace {

constexpr std::size_t kAlign = 16;

// acc[0..n) += scale * q[0..n): the plain form, and the reference for the SIMD ones.
template <typename Q>
void AddLeafPlain(float* acc, const Q* q, float scale, int n) {
  for (int k = 0; k < n; ++k) acc[k] += scale * static_cast<float>(q[k]);
}

void AddLeafSimd(float* acc, const int8_t* q, float scale, int n) {
  int k = 0;
#if defined(MYOFACE_SHAPE_SSE2)
  const __m128 s = _mm_set1_ps(scale);
  const auto add4 = [&](int at, __m128i i32) {
    _mm_storeu_ps(acc + at,
                  _mm_add_ps(_mm_loadu_ps(acc + at), _mm_mul_ps(s, _mm_cvtepi32_ps(i32))));
  };
  // Sign extension without SSE4.1: put each byte in the high half of a lane, shift back.
  for (; k + 16 <= n; k += 16) {
    const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(q + k));
    const __m128i lo = _mm_srai_epi16(_mm_unpacklo_epi8(b, b), 8);
    const __m128i hi = _mm_srai_epi16(_mm_unpackhi_epi8(b, b), 8);
    add4(k, _mm_srai_epi32(_mm_unpacklo_epi16(lo, lo), 16));
    add4(k + 4, _mm_srai_epi32(_mm_unpackhi_epi16(lo, lo), 16));
    add4(k + 8, _mm_srai_epi32(_mm_unpacklo_epi16(hi, hi), 16));
    add4(k + 12, _mm_srai_epi32(_mm_unpackhi_epi16(hi, hi), 16));
  }
  for (; k + 8 <= n; k += 8) {
    const __m128i b = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(q + k));
    const __m128i lo = _mm_srai_epi16(_mm_unpacklo_epi8(b, b), 8);
    add4(k, _mm_srai_epi32(_mm_unpacklo_epi16(lo, lo), 16));
    add4(k + 4, _mm_srai_epi32(_mm_unpackhi_epi16(lo, lo), 16));
  }
#elif defined(MYOFACE_SHAPE_NEON)
  for (; k + 16 <= n; k += 16) {
    const int8x16_t b = vld1q_s8(q + k);
    const int16x8_t lo = vmovl_s8(vget_low_s8(b)), hi = vmovl_s8(vget_high_s8(b));
    vst1q_f32(acc + k,
              vmlaq_n_f32(vld1q_f32(acc + k), vcvtq_f32_s32(vmovl_s16(vget_low_s16(lo))), scale));
    vst1q_f32(acc + k + 4, vmlaq_n_f32(vld1q_f32(acc + k + 4),
                                       vcvtq_f32_s32(vmovl_s16(vget_high_s16(lo))), scale));
    vst1q_f32(acc + k + 8, vmlaq_n_f32(vld1q_f32(acc + k + 8),
                                       vcvtq_f32_s32(vmovl_s16(vget_low_s16(hi))), scale));
    vst1q_f32(acc + k + 12, vmlaq_n_f32(vld1q_f32(acc + k + 12),
                                        vcvtq_f32_s32(vmovl_s16(vget_high_s16(hi))), scale));
  }
  for (; k + 8 <= n; k += 8) {
    const int16x8_t lo = vmovl_s8(vld1_s8(q + k));
    vst1q_f32(acc + k,
              vmlaq_n_f32(vld1q_f32(acc + k), vcvtq_f32_s32(vmovl_s16(vget_low_s16(lo))), scale));
    vst1q_f32(acc + k + 4, vmlaq_n_f32(vld1q_f32(acc + k + 4),
                                       vcvtq_f32_s32(vmovl_s16(vget_high_s16(lo))), scale));
  }
#endif
  AddLeafPlain(acc + k, q + k, scale, n - k);
}

void AddLeafSimd(float* acc, const int16_t* q, float scale, int n) {
  int k = 0;
#if defined(MYOFACE_SHAPE_SSE2)
  const __m128 s = _mm_set1_ps(scale);
  for (; k + 8 <= n; k += 8) {
    const __m128i w = _mm_loadu_si128(reinterpret_cast<const __m128i*>(q + k));
    const __m128 a = _mm_cvtepi32_ps(_mm_srai_epi32(_mm_unpacklo_epi16(w, w), 16));
    const __m128 b = _mm_cvtepi32_ps(_mm_srai_epi32(_mm_unpackhi_epi16(w, w), 16));
    _mm_storeu_ps(acc + k, _mm_add_ps(_mm_loadu_ps(acc + k), _mm_mul_ps(s, a)));
    _mm_storeu_ps(acc + k + 4, _mm_add_ps(_mm_loadu_ps(acc + k + 4), _mm_mul_ps(s, b)));
  }
#elif defined(MYOFACE_SHAPE_NEON)
  for (; k + 8 <= n; k += 8) {
    const int16x8_t w = vld1q_s16(q + k);
    vst1q_f32(acc + k,
              vmlaq_n_f32(vld1q_f32(acc + k), vcvtq_f32_s32(vmovl_s16(vget_low_s16(w))), scale));
    vst1q_f32(acc + k + 4, vmlaq_n_f32(vld1q_f32(acc + k + 4),
                                       vcvtq_f32_s32(vmovl_s16(vget_high_s16(w))), scale));
  }
#endif
  AddLeafPlain(acc + k, q + k, scale, n - k);
}

// One tree: the leaf reached by the pixel differences (dlib's regression_tree::operator():
// left child 2i+1 when the difference exceeds the threshold, else right child 2i+2).
inline int WalkTree(const ShapeSplit* nodes, int depth, const int16_t* pixels) {
  int i = 0;
  for (int d = 0; d < depth; ++d) {
    const ShapeSplit& s = nodes[i];
    i = 2 * i + (pixels[s.idx1] - pixels[s.idx2] > s.thresh ? 1 : 2);
  }
  return i - ((1 << depth) - 1);
}

}  // namespace

std::size_t ShapePredictor::ScratchBytes(int points, int features) {
  const auto up = [](std::size_t b) { return Arena::AlignUp(b, kAlign); };
  const std::size_t p2 = 2 * static_cast<std::size_t>(points),
                    f = static_cast<std::size_t>(features);
  return up(p2 * sizeof(float)) + up(p2 * sizeof(double)) + up(f * sizeof(int16_t)) +
         up(f * sizeof(float));
}

Status ShapePredictor::Init(const ShapeModel* model, Arena* arena) {
  model_ = nullptr;
  if (model == nullptr || arena == nullptr || model->num_points <= 0)
    return Status::Error(StatusCode::kInvalidArgument, "shape predictor: no model or arena");
  const std::size_t p2 = 2 * static_cast<std::size_t>(model->num_points);
  const std::size_t f = static_cast<std::size_t>(model->features_per_level);
  const std::size_t mark = arena->used();
  void *shape = nullptr, *centred = nullptr, *pixels = nullptr, *features = nullptr;
  Status st = arena->Allocate(p2 * sizeof(float), kAlign, &shape);
  if (st.ok()) st = arena->Allocate(p2 * sizeof(double), kAlign, &centred);
  if (st.ok()) st = arena->Allocate(f * sizeof(int16_t), kAlign, &pixels);
  if (st.ok()) st = arena->Allocate(f * sizeof(float), kAlign, &features);
  if (!st.ok()) {
    arena->RewindTo(mark);
    return Status::Error(st.code(), "shape predictor scratch: %s", st.message());
  }
  shape_ = static_cast<float*>(shape);
  mean_centred_ = static_cast<double*>(centred);
  pixels_ = static_cast<int16_t*>(pixels);
  last_features_ = static_cast<float*>(features);
  std::memset(last_features_, 0, f * sizeof(float));
  // The mean shape's side of the similarity fit is the same every call: centre it once.
  const int n = model->num_points;
  double cx = 0, cy = 0;
  for (int i = 0; i < n; ++i) {
    cx += model->mean_shape[2 * i];
    cy += model->mean_shape[2 * i + 1];
  }
  cx /= n;
  cy /= n;
  mean_norm_ = 0;
  for (int i = 0; i < n; ++i) {
    mean_centred_[2 * i] = model->mean_shape[2 * i] - cx;
    mean_centred_[2 * i + 1] = model->mean_shape[2 * i + 1] - cy;
    mean_norm_ += mean_centred_[2 * i] * mean_centred_[2 * i] +
                  mean_centred_[2 * i + 1] * mean_centred_[2 * i + 1];
  }
  model_ = model;
  return Status::Ok();
}

void ShapePredictor::SampleLevel(const GrayView& image, int level, double ox, double oy, double sx,
                                 double sy) {
  const ShapeModel& m = *model_;
  const int n = m.num_points;
  // The similarity (scaled rotation [a -b; b a]) taking the mean shape onto the current
  // one in the least-squares sense: dlib's find_similarity_transform (Umeyama) reduced to
  // its 2-D closed form.
  double ccx = 0, ccy = 0;
  for (int i = 0; i < n; ++i) {
    ccx += shape_[2 * i];
    ccy += shape_[2 * i + 1];
  }
  ccx /= n;
  ccy /= n;
  double dot = 0, cross = 0;
  for (int i = 0; i < n; ++i) {
    const double px = mean_centred_[2 * i], py = mean_centred_[2 * i + 1];
    const double qx = shape_[2 * i] - ccx, qy = shape_[2 * i + 1] - ccy;
    dot += px * qx + py * qy;
    cross += px * qy - py * qx;
  }
  const float a = static_cast<float>(mean_norm_ > 0 ? dot / mean_norm_ : 1.0);
  const float b = static_cast<float>(mean_norm_ > 0 ? cross / mean_norm_ : 0.0);
  const int f = m.features_per_level;
  const uint16_t* anchors = m.anchors + static_cast<std::size_t>(level) * f;
  const float* deltas = m.deltas + static_cast<std::size_t>(level) * f * 2;
  for (int k = 0; k < f; ++k) {
    const float dx = deltas[2 * k], dy = deltas[2 * k + 1];
    const int an = anchors[k];
    const float u = (a * dx - b * dy) + shape_[2 * an];
    const float v = (b * dx + a * dy) + shape_[2 * an + 1];
    const double px = std::floor(ox + sx * static_cast<double>(u) + 0.5);
    const double py = std::floor(oy + sy * static_cast<double>(v) + 0.5);
    // Outside the image the pixel reads 0, as in dlib.
    pixels_[k] =
        (px >= 0 && py >= 0 && px < image.width && py < image.height)
            ? static_cast<int16_t>(image.data[static_cast<std::ptrdiff_t>(py) * image.stride_bytes +
                                              static_cast<std::ptrdiff_t>(px)])
            : int16_t{0};
  }
}

void ShapePredictor::Predict(const GrayView& image, long left, long top, long right, long bottom,
                             float* x, float* y) {
  const ShapeModel& m = *model_;
  const int n2 = 2 * m.num_points;
  std::memcpy(shape_, m.mean_shape, static_cast<std::size_t>(n2) * sizeof(float));
  // dlib's unnormalizing_tform(rect): (0,0) -> top-left corner, (1,1) -> bottom-right.
  const double ox = static_cast<double>(left), oy = static_cast<double>(top);
  const double sx = static_cast<double>(right - left), sy = static_cast<double>(bottom - top);
  const int trees = m.trees_per_level, depth = m.tree_depth, leaves = 1 << depth;
  const std::size_t nodes_per_tree = static_cast<std::size_t>(leaves - 1);
  const std::size_t values_per_tree = static_cast<std::size_t>(leaves) * n2;
  for (int level = 0; level < m.num_levels; ++level) {
    SampleLevel(image, level, ox, oy, sx, sy);
    const std::size_t first = static_cast<std::size_t>(level) * trees;
    for (int t = 0; t < trees; ++t) {
      const std::size_t tree = first + static_cast<std::size_t>(t);
      const int leaf = WalkTree(m.splits + tree * nodes_per_tree, depth, pixels_);
      const std::size_t at = tree * values_per_tree + static_cast<std::size_t>(leaf) * n2;
      const float scale = m.leaf_scales[tree];
      if (m.leaf_bits == 8) {
        const int8_t* q = static_cast<const int8_t*>(m.leaves) + at;
        simd_ ? AddLeafSimd(shape_, q, scale, n2) : AddLeafPlain(shape_, q, scale, n2);
      } else {
        const int16_t* q = static_cast<const int16_t*>(m.leaves) + at;
        simd_ ? AddLeafSimd(shape_, q, scale, n2) : AddLeafPlain(shape_, q, scale, n2);
      }
    }
  }
  for (int k = 0; k < m.features_per_level; ++k) last_features_[k] = static_cast<float>(pixels_[k]);
  for (int i = 0; i < m.num_points; ++i) {
    x[i] = static_cast<float>(ox + sx * static_cast<double>(shape_[2 * i]));
    y[i] = static_cast<float>(oy + sy * static_cast<double>(shape_[2 * i + 1]));
  }
}

}  // namespace myoface::platform
