#pragma once
// A test decoder of VMC datagrams written from EVMC4U's marionette
// (github.com/gpsnmeajp/EasyVirtualMotionCaptureForUnity, EVMC4U/ExternalReceiver.cs):
// its message dispatch (/VMC/Ext/OK, T, Root/Pos, Bone/Pos, Blend/Val, Blend/Apply), its
// defaults (RootPositionSynchronize, RootRotationSynchronize, BonePositionSynchronize,
// BlendShapeSynchronize all on), its bone table (HumanBodyBones names), its blend-shape
// key lookup (lower case, VRM 0.x <-> 1.0 fallback names) and what it applies to the
// avatar. OSC itself is parsed with Debian's oscpack, not our codec. Never written from
// our encoder. Test-only.
#include <algorithm>
#include <cctype>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <oscpack/osc/OscReceivedElements.h>

#include "unity_math.h"

namespace myoface::sinks::test {

/// The avatar a marionette drives: which blend-shape clips it has (the keys EVMC4U
/// builds: a preset's enum name, else the clip's own name) and which humanoid bones.
struct Evmc4uAvatar {
  bool vrm1 = false;               ///< UniVRM10 expressions instead of a VRM 0.x proxy.
  std::vector<std::string> clips;  ///< e.g. "Joy", "Blink_L", or "eyeBlinkLeft" (Perfect Sync).
  /// UnityEngine.HumanBodyBones names the avatar has (GetBoneTransform != null).
  std::set<std::string> bones = {"Hips", "Spine",   "Chest",    "Neck",
                                 "Head", "LeftEye", "RightEye", "Jaw"};
};

/// UniVRM's VRM 0.x BlendShapePreset names (without Unknown).
inline std::vector<std::string> Vrm0Presets() {
  return {"Neutral",  "A",        "I",         "U",       "E",      "O",
          "Blink",    "Joy",      "Angry",     "Sorrow",  "Fun",    "LookUp",
          "LookDown", "LookLeft", "LookRight", "Blink_L", "Blink_R"};
}
/// UniVRM10's ExpressionPreset names (without custom).
inline std::vector<std::string> Vrm1Presets() {
  return {"happy",      "angry",  "sad",      "relaxed",  "surprised", "aa",
          "ih",         "ou",     "ee",       "oh",       "blink",     "blinkLeft",
          "blinkRight", "lookUp", "lookDown", "lookLeft", "lookRight", "neutral"};
}

class Evmc4uReceiver {
 public:
  explicit Evmc4uReceiver(Evmc4uAvatar avatar) : avatar_(std::move(avatar)) {
    for (const std::string& c : avatar_.clips) keys_.insert(Lower(c));
  }

  /// uOSC hands each message of a datagram (bundles flattened) to ProcessMessage.
  void Receive(const uint8_t* data, std::size_t size) {
    osc::ReceivedPacket p(reinterpret_cast<const char*>(data),
                          static_cast<osc::osc_bundle_element_size_t>(size));
    Walk(p);
  }

  int available = 0;
  float time = 0;
  unity::Vector3 root_position;
  unity::Quaternion root_rotation;
  /// Per humanoid bone the avatar has: the transform's localPosition / localRotation
  /// after BoneSynchronizeByTable.
  std::map<std::string, unity::Vector3> bone_position;
  std::map<std::string, unity::Quaternion> bone_rotation;
  /// The avatar's clip values after the last /VMC/Ext/Blend/Apply (lower-case keys).
  std::map<std::string, float> applied;
  /// Blend/Val keys that matched no clip of the avatar (EVMC4U drops them silently).
  std::set<std::string> unmatched;
  int applies = 0;

  float Clip(const std::string& name) const {
    auto it = applied.find(Lower(name));
    return it == applied.end() ? 0.0f : it->second;
  }

 private:
  static std::string Lower(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  }

  void Walk(const osc::ReceivedPacket& p) {
    if (p.IsBundle()) {
      osc::ReceivedBundle b(p);
      for (auto it = b.ElementsBegin(); it != b.ElementsEnd(); ++it) {
        if (it->IsBundle()) {
          Walk(osc::ReceivedPacket(it->Contents(), it->Size()));
        } else {
          Message(osc::ReceivedMessage(*it));
        }
      }
    } else {
      Message(osc::ReceivedMessage(p));
    }
  }

  void Message(const osc::ReceivedMessage& m) {
    const std::string address = m.AddressPattern();
    std::vector<osc::ReceivedMessageArgument> v;
    for (auto it = m.ArgumentsBegin(); it != m.ArgumentsEnd(); ++it) v.push_back(*it);
    auto is_f = [&v](std::size_t i) { return i < v.size() && v[i].IsFloat(); };
    auto is_s = [&v](std::size_t i) { return i < v.size() && v[i].IsString(); };
    if (address == "/VMC/Ext/OK" && !v.empty() && v[0].IsInt32()) {
      available = static_cast<int>(v[0].AsInt32());
    } else if (address == "/VMC/Ext/T" && is_f(0)) {
      time = v[0].AsFloat();
    } else if (address == "/VMC/Ext/Root/Pos" && is_s(0) && is_f(1) && is_f(2) && is_f(3) &&
               is_f(4) && is_f(5) && is_f(6) && is_f(7)) {
      root_position = {v[1].AsFloat(), v[2].AsFloat(), v[3].AsFloat()};
      root_rotation = {v[4].AsFloat(), v[5].AsFloat(), v[6].AsFloat(), v[7].AsFloat()};
    } else if (address == "/VMC/Ext/Bone/Pos" && is_s(0) && is_f(1) && is_f(2) && is_f(3) &&
               is_f(4) && is_f(5) && is_f(6) && is_f(7)) {
      // HumanBodyBonesTryParse, then BoneSynchronize on the avatar's transform of that
      // bone: localPosition (BonePositionSynchronize) and localRotation.
      const std::string bone = v[0].AsString();
      if (avatar_.bones.count(bone) != 0) {
        bone_position[bone] = {v[1].AsFloat(), v[2].AsFloat(), v[3].AsFloat()};
        bone_rotation[bone] = {v[4].AsFloat(), v[5].AsFloat(), v[6].AsFloat(), v[7].AsFloat()};
      }
    } else if (address == "/VMC/Ext/Blend/Val" && is_s(0) && is_f(1)) {
      SetBlend(v[0].AsString(), v[1].AsFloat());
    } else if (address == "/VMC/Ext/Blend/Apply") {
      for (const auto& kv : pending_) applied[kv.first] = kv.second;
      ++applies;
    }
  }

  // SetBlend: the key in lower case; if the avatar has no such clip, the other VRM
  // version's name for it.
  void SetBlend(const std::string& key, float value) {
    std::string k = Lower(key);
    if (keys_.count(k) == 0) {
      static const std::map<std::string, std::string> v1_to_v0 = {{"happy", "joy"},
                                                                  {"sad", "sorrow"},
                                                                  {"relaxed", "fun"},
                                                                  {"aa", "a"},
                                                                  {"ih", "i"},
                                                                  {"ou", "u"},
                                                                  {"ee", "e"},
                                                                  {"oh", "o"},
                                                                  {"blinkleft", "blink_l"},
                                                                  {"blinkright", "blink_r"}};
      static const std::map<std::string, std::string> v0_to_v1 = {{"joy", "happy"},
                                                                  {"sorrow", "sad"},
                                                                  {"fun", "relaxed"},
                                                                  {"a", "aa"},
                                                                  {"i", "ih"},
                                                                  {"u", "ou"},
                                                                  {"e", "ee"},
                                                                  {"o", "oh"},
                                                                  {"blink_l", "blinkleft"},
                                                                  {"blink_r", "blinkright"}};
      const auto& table = avatar_.vrm1 ? v0_to_v1 : v1_to_v0;
      auto it = table.find(k);
      if (it != table.end()) k = it->second;
    }
    if (keys_.count(k) == 0) {
      unmatched.insert(key);
      return;
    }
    pending_[k] = value;
  }

  Evmc4uAvatar avatar_;
  std::set<std::string> keys_;
  std::map<std::string, float> pending_;
};

}  // namespace myoface::sinks::test
