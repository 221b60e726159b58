#include "solver_test_frames.h"

#include <cmath>

#include <Eigen/Geometry>

namespace myoface::test {

Eigen::Matrix3f RotationOf(const TruePose& p) {
  constexpr float kDeg = 3.14159265358979f / 180.0f;
  const Eigen::Matrix3f frontal = Eigen::Vector3f(1.0f, -1.0f, -1.0f).asDiagonal();
  return frontal * (Eigen::AngleAxisf(p.yaw_deg * kDeg, Eigen::Vector3f::UnitY()) *
                    Eigen::AngleAxisf(p.pitch_deg * kDeg, Eigen::Vector3f::UnitX()) *
                    Eigen::AngleAxisf(p.roll_deg * kDeg, Eigen::Vector3f::UnitZ()))
                       .toRotationMatrix();
}

void RenderFace(const SyntheticFace& face, const float* c, const TruePose& pose,
                const float* offset_xyz, float noise_px, std::mt19937* rng, Landmarks* out) {
  float xyz[SyntheticFace::kPoints * 3];
  face.Evaluate(c, xyz, nullptr);
  const Eigen::Matrix3f R = RotationOf(pose);
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  out->count = SyntheticFace::kPoints;
  out->success = true;
  for (int k = 0; k < SyntheticFace::kPoints; ++k) {
    Eigen::Vector3f X(xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]);
    if (offset_xyz) X += Eigen::Vector3f(offset_xyz + 3 * k);
    const Eigen::Vector3f Y = R * X;
    out->x_px[k] = pose.scale * Y.x() + pose.tx + (noise_px > 0 ? noise_px * gauss(*rng) : 0.0f);
    out->y_px[k] = pose.scale * Y.y() + pose.ty + (noise_px > 0 ? noise_px * gauss(*rng) : 0.0f);
    out->confidence[k] = 1.0f;
  }
}

float AngleBetweenDeg(const Eigen::Matrix3f& a, const float q[4]) {
  const Eigen::Quaternionf qa(a);
  const Eigen::Quaternionf qb(q[0], q[1], q[2], q[3]);
  return qa.angularDistance(qb.normalized()) * 180.0f / 3.14159265358979f;
}

}  // namespace myoface::test
