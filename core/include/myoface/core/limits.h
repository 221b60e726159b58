#pragma once
// Fixed capacities of the whole runtime. Every buffer is sized from these at init, so a
// frame never allocates. Exceeding one is a load/config error that names the limit.
namespace myoface {

/// Landmarks per frame (dlib gives 68; the headroom allows denser trackers).
constexpr int kMaxLandmarks = 128;
/// Muscles (contraction parameters) in one rig.
constexpr int kMaxMuscles = 64;
/// Named expressions in one rig (7 basic + presets).
constexpr int kMaxExpressions = 16;
/// FACS action units reported.
constexpr int kMaxActionUnits = 32;
/// Bytes of a rig name, muscle name or expression name, including the terminating NUL.
constexpr int kMaxNameBytes = 48;

}  // namespace myoface
