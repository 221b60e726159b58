#pragma once
// A test decoder of iFacialMocap datagrams written from a public receiver's parser:
// VMagicMirror's iFacialMocapReceiver (github.com/malaybaku/VMagicMirror,
// Baku.VMagicMirror.ExternalTracker.iFacialMocap: DeserializeMessageWithLessGcAlloc,
// ParseBlendShapes, ParseRotations, ApplyDeserializeResult) and its names
// (iFacialMocapBlendShapeNames). Never from our encoder. Test-only.
#include <map>
#include <string>

#include "unity_math.h"

namespace myoface::sinks::test {

struct IFacialMocapReading {
  bool accepted = false;               ///< The message passed the '=' validation.
  std::map<std::string, float> blend;  ///< key -> value * 0.01, as ParseBlendShapes stores it.
  bool has_head = false;
  unity::Vector3 head_euler;  ///< _rotationData["head"]
  unity::Quaternion head;     ///< FaceTransform.Rotation = Quaternion.Euler(head_euler)
};

/// Unity's Quaternion.Euler(x, y, z): rotation about z, then x, then y (Ry * Rx * Rz).
inline unity::Quaternion UnityEuler(const unity::Vector3& e) {
  const unity::Quaternion qy = unity::AngleAxis(e.y, {0, 1, 0});
  const unity::Quaternion qx = unity::AngleAxis(e.x, {1, 0, 0});
  const unity::Quaternion qz = unity::AngleAxis(e.z, {0, 0, 1});
  return unity::Mul(unity::Mul(qy, qx), qz);
}

inline IFacialMocapReading ReadIFacialMocap(const std::string& raw) {
  IFacialMocapReading r;
  // Sanitised: every space removed.
  std::string sb;
  for (char c : raw) {
    if (c != ' ') sb += c;
  }
  // Exactly one '=', not the last character.
  int equal = -1, found = 0;
  for (std::size_t i = 0; i < sb.size(); ++i) {
    if (sb[i] == '=') {
      if (found++ == 0)
        equal = static_cast<int>(i);
      else
        equal = -1;
    }
  }
  if (found != 1 || equal == -1 || equal == static_cast<int>(sb.size()) - 1) return r;
  r.accepted = true;
  // Blend shapes: sections ended by '|' before '='; "key-int" split at the first '-'
  // (each '-' tried in turn; an int.TryParse that fails stores nothing).
  std::size_t start = 0;
  for (std::size_t i = 0; i < static_cast<std::size_t>(equal); ++i) {
    if (sb[i] != '|') continue;
    const std::string section = sb.substr(start, i - start);
    start = i + 1;
    for (std::size_t j = 0; j < section.size(); ++j) {
      if (section[j] != '-') continue;
      const std::string key = section.substr(0, j), num = section.substr(j + 1);
      char* end = nullptr;
      const long v = std::strtol(num.c_str(), &end, 10);
      if (!num.empty() && end != nullptr && *end == '\0')
        r.blend[key] = static_cast<float>(v) * 0.01f;
    }
  }
  // Rotations: sections ended by '|' after '='; "head#x,y,z" (other keys ignored).
  start = static_cast<std::size_t>(equal) + 1;
  for (std::size_t i = start; i < sb.size(); ++i) {
    if (sb[i] != '|') continue;
    const std::string section = sb.substr(start, i - start);
    start = i + 1;
    int hash = -1, xcomma = -1, ycomma = -1;
    std::string key;
    for (std::size_t j = 0; j < section.size(); ++j) {
      const char c = section[j];
      if (c == '#') {
        hash = static_cast<int>(j);
        key = section.substr(0, j);
        if (key != "head") {
          key.clear();
          break;
        }
      }
      if (c == ',') {
        if (xcomma == -1)
          xcomma = static_cast<int>(j);
        else
          ycomma = static_cast<int>(j);
      }
    }
    if (key.empty() || hash < 0 || xcomma < 0 || ycomma < 0) continue;
    auto parse = [](const std::string& t, float* out) {
      char* end = nullptr;
      *out = std::strtof(t.c_str(), &end);
      return !t.empty() && end != nullptr && *end == '\0';
    };
    float x, y, z;
    if (parse(section.substr(hash + 1, xcomma - hash - 1), &x) &&
        parse(section.substr(xcomma + 1, ycomma - xcomma - 1), &y) &&
        parse(section.substr(ycomma + 1), &z)) {
      r.has_head = true;
      r.head_euler = {x, y, z};
    }
  }
  r.head = UnityEuler(r.head_euler);
  return r;
}

/// The ARKit-named keys VMagicMirror reads (iFacialMocapBlendShapeNames), as listed there.
inline const char* const* VmmNames(int* count) {
  static const char* const names[] = {
      "eyeBlink_L",     "eyeLookUp_L",    "eyeLookDown_L",    "eyeLookIn_L",     "eyeLookOut_L",
      "eyeWide_L",      "eyeSquint_L",    "eyeBlink_R",       "eyeLookUp_R",     "eyeLookDown_R",
      "eyeLookIn_R",    "eyeLookOut_R",   "eyeWide_R",        "eyeSquint_R",     "mouthLeft",
      "mouthSmile_L",   "mouthFrown_L",   "mouthPress_L",     "mouthUpperUp_L",  "mouthLowerDown_L",
      "mouthStretch_L", "mouthDimple_L",  "mouthRight",       "mouthSmile_R",    "mouthFrown_R",
      "mouthPress_R",   "mouthUpperUp_R", "mouthLowerDown_R", "mouthStretch_R",  "mouthDimple_R",
      "mouthClose",     "mouthFunnel",    "mouthPucker",      "mouthShrugUpper", "mouthShrugLower",
      "mouthRollUpper", "mouthRollLower", "jawOpen",          "jawForward",      "jawLeft",
      "jawRight",       "noseSneer_L",    "noseSneer_R",      "cheekPuff",       "cheekSquint_L",
      "cheekSquint_R",  "tongueOut",      "browDown_L",       "browOuterUp_L",
      "browDown_Right",  // sic: VMagicMirror's constant; iFacialMocap sends browDown_R
      "browOuterUp_R",  "browInnerUp"};
  *count = static_cast<int>(sizeof names / sizeof names[0]);
  return names;
}

}  // namespace myoface::sinks::test
