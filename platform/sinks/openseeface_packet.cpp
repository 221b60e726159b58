// OpenSeeFace packet layout: explicit little-endian byte order (bit patterns shifted out
// byte by byte), so the code is right on big-endian hosts too.
#include "myoface/platform/sinks/openseeface_packet.h"

#include <cmath>
#include <cstring>

namespace myoface::sinks {

const char* const kOpenSeeFaceFeatureNames[kOpenSeeFaceFeatures] = {"eye_l",
                                                                    "eye_r",
                                                                    "eyebrow_steepness_l",
                                                                    "eyebrow_updown_l",
                                                                    "eyebrow_quirk_l",
                                                                    "eyebrow_steepness_r",
                                                                    "eyebrow_updown_r",
                                                                    "eyebrow_quirk_r",
                                                                    "mouth_corner_updown_l",
                                                                    "mouth_corner_inout_l",
                                                                    "mouth_corner_updown_r",
                                                                    "mouth_corner_inout_r",
                                                                    "mouth_open",
                                                                    "mouth_wide"};

namespace {

class Writer {
 public:
  explicit Writer(uint8_t* p) : p_(p) {}
  void U8(uint8_t v) { *p_++ = v; }
  void U32(uint32_t v) {
    for (int i = 0; i < 4; ++i) *p_++ = static_cast<uint8_t>(v >> (8 * i));
  }
  void U64(uint64_t v) {
    for (int i = 0; i < 8; ++i) *p_++ = static_cast<uint8_t>(v >> (8 * i));
  }
  void F32(float f) {
    uint32_t v;
    std::memcpy(&v, &f, 4);
    U32(v);
  }
  void F64(double d) {
    uint64_t v;
    std::memcpy(&v, &d, 8);
    U64(v);
  }
  const uint8_t* pos() const { return p_; }

 private:
  uint8_t* p_;
};

class Reader {
 public:
  explicit Reader(const uint8_t* p) : p_(p) {}
  uint8_t U8() { return *p_++; }
  uint32_t U32() {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(*p_++) << (8 * i);
    return v;
  }
  uint64_t U64() {
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(*p_++) << (8 * i);
    return v;
  }
  float F32() {
    uint32_t v = U32();
    float f;
    std::memcpy(&f, &v, 4);
    return f;
  }
  double F64() {
    uint64_t v = U64();
    double d;
    std::memcpy(&d, &v, 8);
    return d;
  }

 private:
  const uint8_t* p_;
};

}  // namespace

void WriteOpenSeeFaceFace(const OpenSeeFaceFace& f, uint8_t* out) {
  Writer w(out);
  w.F64(f.time);
  w.U32(static_cast<uint32_t>(f.id));
  w.F32(f.width);
  w.F32(f.height);
  w.F32(f.right_eye_open);
  w.F32(f.left_eye_open);
  w.U8(f.success);
  w.F32(f.pnp_error);
  for (float v : f.quaternion_xyzw) w.F32(v);
  for (float v : f.euler_deg) w.F32(v);
  for (float v : f.translation) w.F32(v);
  for (float v : f.confidence) w.F32(v);
  for (int k = 0; k < kOpenSeeFaceLandmarks; ++k) {
    w.F32(f.landmark_x[k]);
    w.F32(f.landmark_y[k]);
  }
  for (const auto& p : f.points3d_wire) {
    w.F32(p[0]);
    w.F32(p[1]);
    w.F32(p[2]);
  }
  for (float v : f.features) w.F32(v);
}

Status DecodeOpenSeeFace(const uint8_t* data, std::size_t size, OpenSeeFaceFace* faces,
                         int max_faces, int* num_faces) {
  *num_faces = 0;
  if (data == nullptr || size == 0) {
    return Status::Error(StatusCode::kParseError, "openseeface: empty datagram");
  }
  if (size % kOpenSeeFaceFaceBytes != 0) {
    return Status::Error(
        StatusCode::kParseError,
        "openseeface: datagram of %zu bytes is not a multiple of %zu (bytes per face)", size,
        kOpenSeeFaceFaceBytes);
  }
  const std::size_t n = size / kOpenSeeFaceFaceBytes;
  if (n > static_cast<std::size_t>(max_faces)) {
    return Status::Error(StatusCode::kParseError,
                         "openseeface: %zu faces in one datagram, limit %d", n, max_faces);
  }
  for (std::size_t i = 0; i < n; ++i) {
    Reader r(data + i * kOpenSeeFaceFaceBytes);
    OpenSeeFaceFace& f = faces[i];
    f.time = r.F64();
    f.id = static_cast<int32_t>(r.U32());
    f.width = r.F32();
    f.height = r.F32();
    f.right_eye_open = r.F32();
    f.left_eye_open = r.F32();
    f.success = r.U8();
    f.pnp_error = r.F32();
    for (float& v : f.quaternion_xyzw) v = r.F32();
    for (float& v : f.euler_deg) v = r.F32();
    for (float& v : f.translation) v = r.F32();
    for (float& v : f.confidence) v = r.F32();
    for (int k = 0; k < kOpenSeeFaceLandmarks; ++k) {
      f.landmark_x[k] = r.F32();
      f.landmark_y[k] = r.F32();
    }
    for (auto& p : f.points3d_wire) {
      p[0] = r.F32();
      p[1] = r.F32();
      p[2] = r.F32();
    }
    for (float& v : f.features) v = r.F32();

    if (f.success > 1) {
      return Status::Error(StatusCode::kParseError,
                           "openseeface face %zu: success byte %u is not 0 or 1", i,
                           static_cast<unsigned>(f.success));
    }
    if (!std::isfinite(f.time)) {
      return Status::Error(StatusCode::kParseError, "openseeface face %zu: time is not finite", i);
    }
    // Every float field, by name and index, so the reason says where the garbage was.
    struct Field {
      const char* name;
      const float* v;
      int n;
    };
    const Field fields[] = {{"width", &f.width, 1},
                            {"height", &f.height, 1},
                            {"right_eye_open", &f.right_eye_open, 1},
                            {"left_eye_open", &f.left_eye_open, 1},
                            {"pnp_error", &f.pnp_error, 1},
                            {"quaternion", f.quaternion_xyzw, 4},
                            {"euler", f.euler_deg, 3},
                            {"translation", f.translation, 3},
                            {"confidence", f.confidence, kOpenSeeFaceLandmarks},
                            {"landmark_x", f.landmark_x, kOpenSeeFaceLandmarks},
                            {"landmark_y", f.landmark_y, kOpenSeeFaceLandmarks},
                            {"points3d", &f.points3d_wire[0][0], kOpenSeeFacePoints3d * 3},
                            {"features", f.features, kOpenSeeFaceFeatures}};
    for (const Field& fl : fields) {
      for (int k = 0; k < fl.n; ++k) {
        if (!std::isfinite(fl.v[k])) {
          return Status::Error(StatusCode::kParseError,
                               "openseeface face %zu: %s[%d] is not finite", i, fl.name, k);
        }
      }
    }
  }
  *num_faces = static_cast<int>(n);
  return Status::Ok();
}

}  // namespace myoface::sinks
