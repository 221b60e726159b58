#pragma once
// The `myoface` OSC schema: addresses and flag bits shared by the encoder and the
// decoder. docs/protocol.md documents every message, type tag and unit.
#include <cstdint>

namespace myoface::sinks::schema {

constexpr const char* kFrame = "/myoface/frame";            ///< ,iidiii
constexpr const char* kPose = "/myoface/pose";              ///< ,fffffffffff
constexpr const char* kMuscles = "/myoface/muscles";        ///< ,f*M
constexpr const char* kExpression = "/myoface/expression";  ///< ,f*E s f
constexpr const char* kAu = "/myoface/au";                  ///< ,(if)*A
constexpr const char* kEyesJaw = "/myoface/eyes_jaw";       ///< ,fff
constexpr const char* kArkit = "/myoface/arkit";            ///< ,f*52 (retarget.h order)
/// Floats in /myoface/arkit: ARKit's 52 blend shapes (ArkitShape order).
constexpr int kArkitFloats = 52;
constexpr const char* kEyes = "/myoface/eyes";                         ///< ,(fiff)*2
constexpr const char* kMuscleNames = "/myoface/muscle_names";          ///< ,ii s*n
constexpr const char* kExpressionNames = "/myoface/expression_names";  ///< ,ii s*n
constexpr const char* kLandmarks = "/myoface/landmarks";               ///< ,ii (fff)*n

/// Bits of the `flags` argument of /myoface/frame.
enum FrameFlag : int32_t {
  kFlagHolding = 1 << 0,      ///< Values are the last valid state, not this frame's solve.
  kFlagCalibrated = 1 << 1,   ///< Contractions are relative to a calibrated neutral.
  kFlagTracked = 1 << 2,      ///< Landmarks came from tracking (not a fresh detection).
  kFlagSanitised = 1 << 3,    ///< Some non-finite input was replaced by 0 in this datagram.
  kFlagAutoNeutral = 1 << 4,  ///< Contractions are relative to the automatic (running) neutral.
  /// /myoface/muscles carries c / far bound (1 = the muscle's far bound, as the glTF
  /// export's morph weights), not contractions in the rig's units.
  kFlagNormalised = 1 << 5,
};

/// Number of floats in /myoface/pose: yaw, pitch, roll (deg), tx, ty (px), scale
/// (px per model unit), qw, qx, qy, qz, residual (px).
constexpr int kPoseFloats = 11;

/// /myoface/eyes type tags: per eye (subject's left, then right) openness, gaze_valid,
/// gaze yaw, pitch (deg).
constexpr const char* kEyesTags = "fifffiff";

}  // namespace myoface::sinks::schema
