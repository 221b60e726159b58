#include "myoface/runtime/rig_solver_binding.h"

#include <cctype>
#include <cmath>
#include <cstring>

#include "myoface/core/limits.h"
#include "myoface/core/math_constants.h"
#include "myoface/core/rotation.h"

namespace myoface {
namespace {

bool HasAu(const RigMuscle& m, int au) {
  for (uint32_t a = 0; a < m.num_aus; ++a)
    if (m.aus[a] == au) return true;
  return false;
}

bool ContainsNoCase(const char* s, const char* needle) {
  const std::size_t n = std::strlen(needle);
  for (; *s; ++s) {
    std::size_t k = 0;
    while (k < n && s[k] && std::tolower(static_cast<unsigned char>(s[k])) == needle[k]) ++k;
    if (k == n) return true;
  }
  return false;
}

bool StartsWithNoCase(const char* s, const char* prefix) {
  for (; *prefix; ++s, ++prefix)
    if (std::tolower(static_cast<unsigned char>(*s)) != *prefix) return false;
  return true;
}

// Side of a muscle from its name: 'L', 'R' or 0 (suffix _L/_R, or prefix Left_/Right_).
char SideOf(const char* name) {
  const std::size_t n = std::strlen(name);
  if (n >= 2 && name[n - 2] == '_') {
    const char s = static_cast<char>(std::toupper(static_cast<unsigned char>(name[n - 1])));
    if (s == 'L' || s == 'R') return s;
  }
  if (StartsWithNoCase(name, "left_")) return 'L';
  if (StartsWithNoCase(name, "right_")) return 'R';
  return 0;
}

template <typename T>
const T* FindVertex(const T* entries, uint32_t n, uint32_t vertex) {
  // Tables are sorted by vertex (the loader checks it).
  uint32_t lo = 0, hi = n;
  while (lo < hi) {
    const uint32_t mid = lo + (hi - lo) / 2;
    if (entries[mid].vertex < vertex)
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo < n && entries[lo].vertex == vertex ? entries + lo : nullptr;
}

int CountRotations(const Rig& rig) {
  int r = 0;
  for (int i = 0; i < rig.num_muscles(); ++i)
    r += rig.muscle(i).params.kind == MuscleKind::kRotation;
  return r;
}

// Distinct AU numbers in ascending order; returns the count (may exceed `cap`).
int CollectAus(const Rig& rig, int* out, int cap) {
  int n = 0;
  for (int au = 1; au <= 99; ++au) {
    bool used = false;
    for (int i = 0; i < rig.num_muscles() && !used; ++i) used = HasAu(rig.muscle(i), au);
    if (!used) continue;
    if (n < cap) out[n] = au;
    ++n;
  }
  return n;
}

// Non-zero (feature point, linear muscle) pairs and (feature point, rotation) pairs.
void CountEntries(const Rig& rig, std::size_t* linear, std::size_t* rotations) {
  *linear = 0;
  *rotations = 0;
  for (int m = 0; m < rig.num_muscles(); ++m) {
    uint32_t n = 0;
    const bool rotation = rig.muscle(m).params.kind == MuscleKind::kRotation;
    const VertexWeight* w = rotation ? rig.rotation_weights(m, &n) : nullptr;
    const InfluenceEntry* e = rotation ? nullptr : rig.influence(m, &n);
    for (int k = 0; k < rig.num_feature_points(); ++k) {
      const uint32_t v = rig.feature_point(k).vertex;
      if (rotation) {
        const VertexWeight* hit = FindVertex(w, n, v);
        *rotations += hit && hit->weight != 0.0f;
      } else {
        *linear += FindVertex(e, n, v) != nullptr;
      }
    }
  }
}

}  // namespace

std::size_t RigSolverBinding::ArenaBytes(const Rig& rig) {
  // Init itself, against measuring arenas: the figure is what Init allocates, by construction.
  return Arena::MeasureWorstCase(
      [&rig](Arena* arena) { return RigSolverBinding().Init(rig, arena); });
}

Status RigSolverBinding::Init(const Rig& rig, Arena* arena,
                              const RigSolverBindingOptions& options) {
  rig_ = nullptr;
  model_ = SolverModel();
  if (arena == nullptr)
    return Status::Error(StatusCode::kInvalidArgument, "RigSolverBinding: arena is null");
  if (!std::isfinite(options.nonrigid_weight) || options.nonrigid_weight < 0.0f)
    return Status::Error(StatusCode::kInvalidArgument,
                         "RigSolverBinding: nonrigid_weight = %g must be >= 0",
                         static_cast<double>(options.nonrigid_weight));
  const int L = rig.num_feature_points(), M = rig.num_muscles(), R = CountRotations(rig);
  int aus[kMaxActionUnits];
  const int A = CollectAus(rig, aus, kMaxActionUnits);
  if (A > kMaxActionUnits)
    return Status::Error(StatusCode::kOutOfMemory,
                         "RigSolverBinding: rig uses %d action units, kMaxActionUnits is %d", A,
                         kMaxActionUnits);
  const std::size_t mark = arena->used();
  std::size_t NL = 0, NR = 0;
  CountEntries(rig, &NL, &NR);
  int *landmark = nullptr, *au_number = nullptr, *rot_muscle = nullptr;
  int *lin_start = nullptr, *lin_muscle = nullptr, *rot_start = nullptr, *rot_index = nullptr;
  float *rigid = nullptr, *neutral = nullptr, *lo = nullptr, *hi = nullptr, *au_from = nullptr;
  float *lin_d = nullptr, *rot_w = nullptr, *rot_axis = nullptr;
  Status st;
  const auto take = [&](auto count, auto** p) {
    if (st.ok()) st = arena->AllocateArray(static_cast<std::size_t>(count), p);
  };
  take(L, &landmark);
  take(L, &rigid);
  take(L * 3, &neutral);
  take(M, &lo);
  take(M, &hi);
  take(A, &au_number);
  take(A * M, &au_from);
  take(L + 1, &lin_start);
  take(NL, &lin_muscle);
  take(NL * 3, &lin_d);
  take(L + 1, &rot_start);
  take(NR, &rot_index);
  take(R, &rot_muscle);
  take(R * L, &rot_w);
  take(R * 3, &rot_axis);
  if (!st.ok()) {
    arena->RewindTo(mark);
    return st;
  }
  if (arena->measuring()) return Status::Ok();  // sized; the arrays are null, nothing to fill

  const float* x0 = rig.neutral_xyz();
  for (int k = 0; k < L; ++k) {
    const RigFeaturePoint& fp = rig.feature_point(k);
    landmark[k] = fp.ibug;
    rigid[k] = fp.rigid ? 1.0f : options.nonrigid_weight;
    for (int a = 0; a < 3; ++a) neutral[3 * k + a] = x0[3 * std::size_t{fp.vertex} + a];
  }
  int r = 0;
  for (int m = 0; m < M; ++m) {
    const RigMuscle& mu = rig.muscle(m);
    lo[m] = mu.range_lo;
    hi[m] = mu.range_hi;
    if (mu.params.kind != MuscleKind::kRotation) continue;
    uint32_t n = 0;
    const VertexWeight* w = rig.rotation_weights(m, &n);
    rot_muscle[r] = m;
    const float* ax = mu.params.axis;
    const float len = std::sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
    for (int a = 0; a < 3; ++a) rot_axis[3 * r + a] = ax[a] / len;
    for (int k = 0; k < L; ++k) {
      const VertexWeight* hit = FindVertex(w, n, rig.feature_point(k).vertex);
      rot_w[r * L + k] = hit ? hit->weight : 0.0f;
    }
    ++r;
  }
  // Per feature point, the linear muscles that move it (ascending) with their
  // displacement, and the rotations that turn it (rig order): the rows of the influence
  // tables are mostly zero at any one point, so Evaluate walks these short lists only.
  std::size_t nl = 0, nr = 0;
  for (int k = 0; k < L; ++k) {
    lin_start[k] = static_cast<int>(nl);
    rot_start[k] = static_cast<int>(nr);
    const uint32_t v = rig.feature_point(k).vertex;
    for (int m = 0; m < M; ++m) {
      if (rig.muscle(m).params.kind == MuscleKind::kRotation) continue;
      uint32_t n = 0;
      const InfluenceEntry* table = rig.influence(m, &n);  // sets n: not in the same call
      const InfluenceEntry* hit = FindVertex(table, n, v);
      if (!hit) continue;
      lin_muscle[nl] = m;
      for (int a = 0; a < 3; ++a) lin_d[3 * nl + a] = hit->d[a];
      ++nl;
    }
    for (int q = 0; q < R; ++q) {
      if (rot_w[q * L + k] != 0.0f) rot_index[nr++] = q;
    }
  }
  lin_start[L] = static_cast<int>(nl);
  rot_start[L] = static_cast<int>(nr);
  // Each AU is driven equally by the muscles that list it (left and right halves average).
  for (int a = 0; a < A; ++a) {
    au_number[a] = aus[a];
    int drivers = 0;
    for (int m = 0; m < M; ++m) drivers += HasAu(rig.muscle(m), aus[a]);
    for (int m = 0; m < M; ++m)
      au_from[a * M + m] = HasAu(rig.muscle(m), aus[a]) ? 1.0f / static_cast<float>(drivers) : 0.0f;
  }

  model_.num_points = L;
  model_.num_muscles = M;
  model_.landmark_index = landmark;
  model_.rigid_weight = rigid;
  model_.neutral_xyz = neutral;
  model_.lo = lo;
  model_.hi = hi;
  model_.evaluate_ctx = this;
  model_.evaluate = &RigSolverBinding::EvaluateThunk;
  model_.num_expressions = rig.num_expressions();
  model_.expression_c = rig.num_expressions() ? rig.expression_contractions(0) : nullptr;
  model_.neutral_expression = rig.FindExpression("neutral");
  model_.num_action_units = A;
  model_.au_number = au_number;
  model_.au_from_muscle = au_from;
  for (int m = 0; m < M; ++m) {
    const RigMuscle& mu = rig.muscle(m);
    if (HasAu(mu, 45) || ContainsNoCase(mu.name, "blink") || ContainsNoCase(mu.name, "palpebral")) {
      const char side = SideOf(mu.name);
      if (side != 'R' && model_.eye_close_muscle_left < 0) model_.eye_close_muscle_left = m;
      if (side != 'L' && model_.eye_close_muscle_right < 0) model_.eye_close_muscle_right = m;
    }
  }
  // Pupils: named "pupil..." or at the MPEG-4 pupil FDPs 3.5 (left) / 3.6 (right).
  for (int k = 0; k < L; ++k) {
    const RigFeaturePoint& fp = rig.feature_point(k);
    const bool left = std::strcmp(fp.fdp, "3.5") == 0, right = std::strcmp(fp.fdp, "3.6") == 0;
    const bool named = std::strncmp(fp.name, "pupil", 5) == 0;
    if (!left && !right && !named) continue;
    const char side = left ? 'L' : right ? 'R' : SideOf(fp.name);
    if (side == 'L' && model_.pupil_point_left < 0) model_.pupil_point_left = k;
    if (side == 'R' && model_.pupil_point_right < 0) model_.pupil_point_right = k;
  }
  for (int pass = 0; pass < 2 && model_.jaw_open_muscle < 0; ++pass)
    for (int m = 0; m < M && model_.jaw_open_muscle < 0; ++m) {
      const RigMuscle& mu = rig.muscle(m);
      // Prefer a rotation (the jaw hinge); fall back to any muscle listing AU 26/27.
      if ((pass == 1 || mu.params.kind == MuscleKind::kRotation) &&
          (HasAu(mu, 26) || HasAu(mu, 27)))
        model_.jaw_open_muscle = m;
    }

  rig_ = &rig;
  num_points_ = L;
  num_muscles_ = M;
  num_rotations_ = R;
  linear_start_ = lin_start;
  linear_muscle_ = lin_muscle;
  linear_d_ = lin_d;
  rotation_start_ = rot_start;
  rotation_index_ = rot_index;
  rotation_muscle_ = rot_muscle;
  rotation_w_ = rot_w;
  rotation_axis_ = rot_axis;
  return Status::Ok();
}

void RigSolverBinding::Evaluate(const float* c, float* xyz_out, float* jacobian_out) const {
  const int L = num_points_, M = num_muscles_;
  for (int k = 0; k < L; ++k) {
    float q[3] = {model_.neutral_xyz[3 * k], model_.neutral_xyz[3 * k + 1],
                  model_.neutral_xyz[3 * k + 2]};
    const int e0 = linear_start_[k], e1 = linear_start_[k + 1];
    // Same order (ascending muscle) as the Deformer's sum; the skipped terms are zero.
    for (int e = e0; e < e1; ++e) {
      const float ce = c[linear_muscle_[e]];
      const float* d = linear_d_ + 3 * e;
      q[0] += ce * d[0];
      q[1] += ce * d[1];
      q[2] += ce * d[2];
    }
    float* jk =
        jacobian_out ? jacobian_out + std::size_t{static_cast<std::size_t>(k)} * 3 * M : nullptr;
    if (jk) {
      for (int i = 0; i < 3 * M; ++i) jk[i] = 0.0f;
      for (int e = e0; e < e1; ++e)
        for (int a = 0; a < 3; ++a) jk[a * M + linear_muscle_[e]] = linear_d_[3 * e + a];
    }
    // Rotations in rig order, after the linear sum, exactly as the Deformer applies them.
    const int r0 = rotation_start_[k], r1 = rotation_start_[k + 1];
    for (int ri = r0; ri < r1; ++ri) {
      const int r = rotation_index_[ri];
      const float w = rotation_w_[r * L + k];
      const int mi = rotation_muscle_[r];
      const MuscleParams& p = rig_->muscle(mi).params;
      const float s = p.degrees_per_unit * kDegToRadF * w;  // d angle / d c
      const float* ax = rotation_axis_ + 3 * r;
      float R[9];
      RotationMatrix(ax, c[mi] * s, R);  // the Deformer's matrix (core/rotation.h)
      const float v[3] = {q[0] - p.pivot[0], q[1] - p.pivot[1], q[2] - p.pivot[2]};
      float rv[3];
      for (int a = 0; a < 3; ++a)
        rv[a] = R[3 * a] * v[0] + R[3 * a + 1] * v[1] + R[3 * a + 2] * v[2];
      for (int a = 0; a < 3; ++a) q[a] = p.pivot[a] + rv[a];
      if (!jk) continue;
      // Chain rule: earlier columns (the linear muscles and the earlier rotations at this
      // point; every other column is zero) are carried through this rotation ...
      const auto turn = [&](int m) {
        const float col[3] = {jk[m], jk[M + m], jk[2 * M + m]};
        for (int a = 0; a < 3; ++a)
          jk[a * M + m] = R[3 * a] * col[0] + R[3 * a + 1] * col[1] + R[3 * a + 2] * col[2];
      };
      for (int e = e0; e < e1; ++e) turn(linear_muscle_[e]);
      for (int rj = r0; rj < ri; ++rj) turn(rotation_muscle_[rotation_index_[rj]]);
      // ... and this rotation's own column is its tangent: d/dtheta R v = k x (R v).
      const float t[3] = {ax[1] * rv[2] - ax[2] * rv[1], ax[2] * rv[0] - ax[0] * rv[2],
                          ax[0] * rv[1] - ax[1] * rv[0]};
      for (int a = 0; a < 3; ++a) jk[a * M + mi] += s * t[a];
    }
    for (int a = 0; a < 3; ++a) xyz_out[3 * k + a] = q[a];
  }
}

void RigSolverBinding::EvaluateThunk(const void* ctx, const float* c, float* xyz_out,
                                     float* jacobian_out) {
  static_cast<const RigSolverBinding*>(ctx)->Evaluate(c, xyz_out, jacobian_out);
}

}  // namespace myoface
