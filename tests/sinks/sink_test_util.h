#pragma once
// Shared fixtures of the sink tests: a small named rig, deterministic FaceStates and
// landmarks, free loopback ports, and a child process with captured stdout (oscdump,
// `myoface receive`).
#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

#include "myoface/runtime/stream_frame.h"

namespace myoface::sinks::test {

/// A rig description: 5 muscles, 9 expressions (the default rig's names), 8 AUs.
struct TestRig {
  static constexpr int kMuscles = 5;
  static constexpr int kExpressions = 9;
  static constexpr int kAus = 8;
  const char* muscles[kMuscles] = {"zygomatic_major_L", "zygomatic_major_R", "frontalis_inner_L",
                                   "orbicularis_oris", "jaw_rotation"};
  const char* expressions[kExpressions] = {"neutral", "happiness", "anger", "surprise", "sadness",
                                           "fear",    "disgust",   "blink", "jaw_open"};
  int aus[kAus] = {1, 2, 4, 12, 15, 18, 20, 26};
  StreamNames names() const;
};

/// A deterministic FaceState for frame `n` of TestRig (values vary with n; all finite).
FaceState MakeState(const TestRig& rig, int n);
/// 68 deterministic landmarks for frame n in a 640x480 image (point 5 missing when
/// `with_missing`).
Landmarks MakeLandmarks(int n, bool with_missing = false);

/// A UDP port on 127.0.0.1 that was free a moment ago.
uint16_t FreeUdpPort();
/// Waits (up to timeout_s) until some socket is bound to UDP `port` (/proc/net/udp{,6}).
bool WaitUntilUdpBound(uint16_t port, double timeout_s);

/// A child process with its stdout and stderr captured through pipes.
class Child {
 public:
  ~Child();
  /// Starts argv[0] with arguments (searched on PATH). False if fork/exec failed.
  bool Start(const std::vector<std::string>& argv);
  /// Reads stdout until `lines` newline-terminated lines arrived or timeout_s passed.
  std::vector<std::string> ReadLines(size_t lines, double timeout_s);
  /// Waits for exit up to timeout_s; returns the exit code, or -1 on timeout (then kills).
  int Wait(double timeout_s);
  /// Sends SIGTERM to this child (only) and reaps it.
  void Stop();
  /// Everything read from stderr so far (drained on Wait/Stop).
  const std::string& err() const { return err_; }

 private:
  void DrainErr();
  pid_t pid_ = -1;
  int out_fd_ = -1, err_fd_ = -1;
  std::string out_buf_, err_;
};

/// Reads a whole file ("" if missing).
std::string ReadFile(const std::string& path);
/// Splits on a single-character separator, keeping empty fields.
std::vector<std::string> Split(const std::string& s, char sep);
/// A fresh temporary directory (removed by the OS eventually; tests clean their files).
std::string TempDir();

}  // namespace myoface::sinks::test
