#pragma once
// The kinds of muscle and of vertex group a rig has: shared by the compiled rig the board
// loads (rig.h) and the host's source form (rig_source.h), std-only so that the board's
// headers need neither <string> nor <vector>.
#include <cstdint>

namespace myoface {

/// Muscle kinds; each becomes one influence table (see docs/model-format.md).
enum class MuscleKind : uint32_t {
  kLinear = 0,     ///< Waters linear muscle, seed eq. (1)-(2).
  kRadial = 1,     ///< Seed eq. (3): b_ij * m_i.
  kGeoface = 2,    ///< The original Parke–Waters program's kernel.
  kSphincter = 3,  ///< Elliptical sphincter pulling towards its centre.
  kRotation = 4,   ///< Weighted rigid rotation about an axis (jaw, eyelids); not linear.
};

/// Name used in JSON for a kind ("linear", ...).
const char* MuscleKindName(MuscleKind kind);

/// How a muscle's vertex group restricts it.
enum class GroupMode : uint32_t {
  kNone = 0,     ///< No group: every vertex may move.
  kWeight = 1,   ///< Displacement scaled by the vertex's group weight (0 outside the group).
  kExclude = 2,  ///< Vertices in the group do not move.
};

}  // namespace myoface
