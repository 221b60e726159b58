#include "myoface/render/rig_observability.h"

#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "myoface/runtime/arena.h"
#include "myoface/runtime/rig_solver_binding.h"

namespace myoface::render {

Status ComputeObservability(const Rig& rig, ObservabilityReport* out) {
  *out = ObservabilityReport();
  std::vector<unsigned char> buffer(RigSolverBinding::ArenaBytes(rig));
  Arena arena(buffer.data(), buffer.size());
  RigSolverBinding binding;
  MYOFACE_RETURN_IF_ERROR(binding.Init(rig, &arena));
  const SolverModel& sm = binding.model();
  const int L = sm.num_points, M = sm.num_muscles;
  std::vector<float> c(M, 0.0f), xyz(static_cast<size_t>(L) * 3),
      jac(static_cast<size_t>(L) * 3 * M);
  binding.Evaluate(c.data(), xyz.data(), jac.data());
  std::vector<int> used;
  for (int k = 0; k < L; ++k) {
    if (sm.landmark_index[k] >= 0) used.push_back(k);
  }
  if (used.empty() || M == 0) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "observability: rig %s has no iBUG feature points or no muscles",
                         rig.name());
  }
  const int rows = static_cast<int>(used.size()) * 2;
  Eigen::MatrixXd A(rows, M);
  for (size_t r = 0; r < used.size(); ++r) {
    for (int a = 0; a < 2; ++a) {
      for (int m = 0; m < M; ++m) {
        A(2 * r + a, m) = jac[(static_cast<size_t>(used[r]) * 3 + a) * M + m];
      }
    }
  }
  out->rows = rows;
  out->muscles = M;
  Eigen::VectorXd range(M);
  for (int m = 0; m < M; ++m) range(m) = sm.hi[m] - sm.lo[m];
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A);
  const Eigen::VectorXd s = svd.singularValues();
  out->singular.assign(s.data(), s.data() + s.size());
  for (int i = 0; i < s.size(); ++i) out->rank += s(i) > 1e-6 * s(0) ? 1 : 0;
  const double inf = std::numeric_limits<double>::infinity();
  out->condition = s(s.size() - 1) > 0 ? s(0) / s(s.size() - 1) : inf;
  const Eigen::MatrixXd Ar = A * range.asDiagonal();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd_r(Ar);
  const Eigen::VectorXd sr = svd_r.singularValues();
  out->singular_range.assign(sr.data(), sr.data() + sr.size());
  out->condition_range = sr(sr.size() - 1) > 0 ? sr(0) / sr(sr.size() - 1) : inf;
  Eigen::MatrixXd inv = Eigen::MatrixXd::Constant(M, M, inf);
  if (out->rank == M) inv = (A.transpose() * A).inverse();
  // Rigid points: displacement over the whole range (tangent x range; rotations exact
  // enough for a rigidity check).
  for (int m = 0; m < M; ++m) {
    MuscleObservability mo;
    mo.name = rig.muscle(m).name;
    mo.column_norm = A.col(m).norm();
    mo.range = range(m);
    mo.noise_gain = out->rank == M ? std::sqrt(inv(m, m)) : inf;
    mo.unique_norm = out->rank == M ? 1.0 / mo.noise_gain : 0.0;
    for (int k = 0; k < L; ++k) {
      if (sm.rigid_weight[k] < 1.0f) continue;
      double d2 = 0;
      for (int a = 0; a < 3; ++a) {
        const double d = jac[(static_cast<size_t>(k) * 3 + a) * M + m] *
                         std::max(std::fabs(sm.lo[m]), std::fabs(sm.hi[m]));
        d2 += d * d;
      }
      mo.max_rigid_motion = std::max(mo.max_rigid_motion, std::sqrt(d2));
    }
    out->per_muscle.push_back(mo);
  }
  return Status::Ok();
}

}  // namespace myoface::render
