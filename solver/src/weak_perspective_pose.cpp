#include "weak_perspective_pose.h"

#include <cmath>

#include <Eigen/Cholesky>

namespace myoface::solver_detail {

bool FitAffinePose(const PoseFitInput& in, WeakPose* pose) {
  // Each image coordinate is an affine function of X: u = p_u . [X 1], v = p_v . [X 1].
  // Both share the same 4x4 normal matrix.
  Eigen::Matrix4f N = Eigen::Matrix4f::Zero();
  Eigen::Vector4f bu = Eigen::Vector4f::Zero(), bv = Eigen::Vector4f::Zero();
  float wsum = 0.0f;
  for (int i = 0; i < in.n; ++i) {
    const float w = in.w[i];
    if (w <= 0.0f) continue;
    const float* X = in.xyz + 3 * in.point[i];
    const Eigen::Vector4f h(X[0], X[1], X[2], 1.0f);
    N.noalias() += w * h * h.transpose();
    bu += w * in.u[i] * h;
    bv += w * in.v[i] * h;
    wsum += w;
  }
  if (wsum <= 0.0f) return false;
  Eigen::LDLT<Eigen::Matrix4f> ldlt(N);
  if (ldlt.info() != Eigen::Success) return false;
  // Reject a rank-deficient system (all points on a plane or line).
  const Eigen::Vector4f d = ldlt.vectorD().cwiseAbs();
  if (!(d.minCoeff() > 1e-6f * d.maxCoeff())) return false;
  const Eigen::Vector4f pu = ldlt.solve(bu), pv = ldlt.solve(bv);
  Eigen::Matrix<float, 2, 3> M;
  M.row(0) = pu.head<3>().transpose();
  M.row(1) = pv.head<3>().transpose();
  // Closest matrix with orthonormal rows (the polar factor U V' of M's SVD), in closed
  // form for 2 rows: Q = (M M')^(-1/2) M. With S = M M' = [a b; b c] and d = det S,
  // sqrt(S) = (S + sqrt(d) I) / sqrt(a + c + 2 sqrt(d)); the singular values of M are
  // the square roots of S's eigenvalues and sum to sqrt(a + c + 2 sqrt(d)). (Eigen's
  // JacobiSVD did this before: same result, but the heaviest template in the solver.)
  const double a = M.row(0).cast<double>().squaredNorm(), c = M.row(1).cast<double>().squaredNorm();
  const double b = M.row(0).cast<double>().dot(M.row(1).cast<double>());
  const double det = a * c - b * b;
  if (!(det > 0.0) || !std::isfinite(det)) return false;
  const double half_gap = std::sqrt(0.25 * (a - c) * (a - c) + b * b);
  const double lambda_max = 0.5 * (a + c) + half_gap, lambda_min = det / lambda_max;
  // sv[1] > 1e-6 sv[0], as singular values.
  if (!(lambda_min > 1e-12 * lambda_max)) return false;
  const double sd = std::sqrt(det), sv_sum = std::sqrt(a + c + 2.0 * sd);
  Eigen::Matrix2d inv_sqrt;
  inv_sqrt << c + sd, -b, -b, a + sd;
  inv_sqrt /= sv_sum * sd;
  const Eigen::Matrix<float, 2, 3> rows = (inv_sqrt * M.cast<double>()).cast<float>();
  Eigen::Matrix3f R;
  R.row(0) = rows.row(0);
  R.row(1) = rows.row(1);
  R.row(2) = rows.row(0).cross(rows.row(1));
  pose->R = R;
  pose->s = static_cast<float>(0.5 * sv_sum);
  pose->t = Eigen::Vector2f(pu[3], pv[3]);
  return std::isfinite(pose->s) && pose->R.allFinite() && pose->t.allFinite();
}

float RefinePose(const PoseFitInput& in, int iterations, WeakPose* pose) {
  float rms = 0.0f;
  for (int it = 0; it <= iterations; ++it) {
    // Parameters: left rotation increment w (R <- exp([w]x) R), scale, translation; J'WJ
    // from the weighted moments of Y = R X (PoseMoments, rotation columns scaled by s).
    PoseMoments moments;
    double jr[6] = {};
    float wr2 = 0.0f, wsum = 0.0f;
    const float s = pose->s;
    for (int i = 0; i < in.n; ++i) {
      const float w = in.w[i];
      if (w <= 0.0f) continue;
      const float* X = in.xyz + 3 * in.point[i];
      const Eigen::Vector3f Y = pose->R * Eigen::Vector3f(X[0], X[1], X[2]);
      const float ru = s * Y.x() + pose->t.x() - in.u[i];
      const float rv = s * Y.y() + pose->t.y() - in.v[i];
      wr2 += w * (ru * ru + rv * rv);
      wsum += w;
      if (it == iterations) continue;  // the last pass only measures the residual
      const double yx = Y.x(), yy = Y.y(), yz = Y.z();
      moments.Add<double>(w, yx, yy, yz);
      AddPoseColumn<double>(s, yx, yy, yz, w * ru, w * rv, jr);
    }
    Eigen::Matrix<float, 6, 6> JtJ = Eigen::Matrix<float, 6, 6>::Zero();
    Eigen::Matrix<float, 6, 1> Jtr;
    if (it < iterations) {
      JtJ = moments.Block(s, true).cast<float>();
      for (int a = 0; a < 6; ++a) Jtr[a] = static_cast<float>(jr[a]);
    }
    rms = wsum > 0.0f ? std::sqrt(wr2 / wsum) : 0.0f;
    if (it == iterations || wsum <= 0.0f) break;
    // A whisper of damping keeps the step defined when the rotation about the view axis
    // and translation are poorly separated (few points).
    JtJ.diagonal().array() += 1e-9f * JtJ.diagonal().array().abs().maxCoeff();
    Eigen::LDLT<Eigen::Matrix<float, 6, 6>> ldlt(JtJ);
    const Eigen::Matrix<float, 6, 1> step = -ldlt.solve(Jtr);
    if (!step.allFinite()) break;
    const Eigen::Vector3f w = step.head<3>();
    const float angle = w.norm();
    if (angle > 0.0f) {
      pose->R = Eigen::AngleAxisf(angle, w / angle).toRotationMatrix() * pose->R;
    }
    pose->s += step[3];
    if (!(pose->s > 0.0f)) pose->s = s * 0.5f;
    pose->t += step.tail<2>();
    if (step.head<4>().cwiseAbs().maxCoeff() < 1e-7f &&
        step.tail<2>().cwiseAbs().maxCoeff() < 1e-5f) {
      // Converged: evaluate the residual once more at the final pose.
      iterations = it + 1;
    }
  }
  // Re-orthonormalise: repeated float increments slowly drift.
  Eigen::Quaternionf q(pose->R);
  q.normalize();
  pose->R = q.toRotationMatrix();
  return rms;
}

Eigen::Matrix<double, 6, 6> PoseMoments::Block(double k, bool full) const {
  const double k2 = k * k;
  Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
  h(0, 0) = k2 * zz;
  h(2, 0) = -k2 * xz;
  h(3, 0) = -k * yz;
  h(5, 0) = -k * z;
  h(1, 1) = k2 * zz;
  h(2, 1) = -k2 * yz;
  h(3, 1) = k * xz;
  h(4, 1) = k * z;
  h(2, 2) = k2 * (xx + yy);
  h(4, 2) = -k * y;
  h(5, 2) = k * x;
  h(3, 3) = xx + yy;
  h(4, 3) = x;
  h(5, 3) = y;
  h(4, 4) = w;
  h(5, 5) = w;
  if (full) h.triangularView<Eigen::StrictlyUpper>() = h.transpose();
  return h;
}

bool FitSimilarity2d(const PoseFitInput& in, float* s_out, float* theta_out,
                     Eigen::Vector2f* t_out) {
  // Model plane points p = (x, -y) (model y is up, image y is down), image points q.
  Eigen::Vector2f mp = Eigen::Vector2f::Zero(), mq = Eigen::Vector2f::Zero();
  float wsum = 0.0f;
  for (int i = 0; i < in.n; ++i) {
    const float w = in.w[i];
    if (w <= 0.0f) continue;
    const float* X = in.xyz + 3 * in.point[i];
    mp += w * Eigen::Vector2f(X[0], -X[1]);
    mq += w * Eigen::Vector2f(in.u[i], in.v[i]);
    wsum += w;
  }
  if (wsum <= 0.0f) return false;
  mp /= wsum;
  mq /= wsum;
  float a = 0.0f, b = 0.0f, var = 0.0f;  // sum w (p.q), sum w (p x q), sum w |p|^2
  for (int i = 0; i < in.n; ++i) {
    const float w = in.w[i];
    if (w <= 0.0f) continue;
    const float* X = in.xyz + 3 * in.point[i];
    const Eigen::Vector2f p = Eigen::Vector2f(X[0], -X[1]) - mp;
    const Eigen::Vector2f q = Eigen::Vector2f(in.u[i], in.v[i]) - mq;
    a += w * p.dot(q);
    b += w * (p.x() * q.y() - p.y() * q.x());
    var += w * p.squaredNorm();
  }
  if (!(var > 0.0f)) return false;
  const float theta = std::atan2(b, a);
  const float s = std::sqrt(a * a + b * b) / var;
  if (!(s > 0.0f) || !std::isfinite(s)) return false;
  const Eigen::Rotation2Df rot(theta);
  *s_out = s;
  *theta_out = theta;
  *t_out = mq - s * (rot * mp);
  return true;
}

}  // namespace myoface::solver_detail
