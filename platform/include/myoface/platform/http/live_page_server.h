#pragma once
// LivePageServer: the page `myoface run --http` serves, on its own thread (libwebsockets).
// The frame thread only Publish()es: a try-lock and a copy into slots sized at Start(), so
// it never waits for the network and never allocates; a frame that finds the slot busy is
// dropped for the page (not for the run). The service thread encodes the JPEG and the JSON
// and sends each client only the newest frame when its socket can take it, so a slow
// client sees fewer frames and holds at most one message in flight.
// What it serves and accepts: docs/live-page.md; its limits: docs/robustness.md.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "myoface/core/face_state.h"
#include "myoface/core/limits.h"
#include "myoface/core/status.h"
#include "myoface/runtime/gray_view.h"

namespace myoface::http {

/// Settings of the page server (from `--http`, `http.*` in the config).
struct LivePageOptions {
  std::string host = "127.0.0.1";  ///< Address to listen on (numeric or a name).
  int port = 8080;                 ///< 1..65535; 0 = any free port (tests).
  /// Listening on an address other than loopback must be asked for explicitly.
  bool allow_remote = false;
  /// Required as `?token=` by the page and the WebSocket; empty = generate 128 random bits.
  std::string token;
  double max_fps = 10;  ///< Page frames per second at most (0.5..60).
  int max_clients = 4;  ///< WebSocket clients at once (1..16); more are refused.
  int max_width = 1920, max_height = 1080;  ///< Largest image the run can hand over.
};

/// The rig the page draws, given once (pointers must outlive the server).
struct LivePageRig {
  int num_vertices = 0;
  const float* neutral_xyz = nullptr;  ///< [num_vertices * 3], model frame.
  int num_triangles = 0;
  const uint32_t* triangles = nullptr;  ///< [num_triangles * 3].
  int num_muscles = 0;
  const char* const* muscle_names = nullptr;  ///< [num_muscles]
  const float* muscle_hi = nullptr;           ///< [num_muscles] far bound of each range.
  int num_expressions = 0;
  const char* const* expression_names = nullptr;
};

/// One frame's numbers for the page (fixed size: copied on the frame thread).
struct LiveSnapshot {
  uint64_t frame = 0;
  float fps = 0;          ///< Frames per second reaching the page's sink.
  float latency_ms = -1;  ///< Capture to sink, or -1 when unknown.
  bool face = false, tracked = false, valid = false;
  int top_expression = -1;  ///< -1 = neutral.
  float top_confidence = 0;
  NeutralSource neutral = NeutralSource::kModel;
  float neutral_confidence = 0;
  int calibrating = 0;  ///< Frames still to collect for a requested calibration.
  float yaw_deg = 0, pitch_deg = 0, roll_deg = 0;
  int num_landmarks = 0;
  float landmarks_px[kMaxLandmarks * 2] = {};
  bool pupil_found[2] = {false, false};
  float pupil_px[2][2] = {};
  float contraction[kMaxMuscles] = {};
};

/// False in a build without the live page (MYOFACE_WITH_HTTP=OFF).
bool LivePageSupportBuiltIn();

/// What the page asked for (bits, TakeRequests()).
enum LivePageRequest : uint32_t { kRequestCalibrate = 1u << 0, kRequestReset = 1u << 1 };

class LivePageServer {
 public:
  LivePageServer();
  ~LivePageServer();
  LivePageServer(const LivePageServer&) = delete;
  LivePageServer& operator=(const LivePageServer&) = delete;

  /// Checks the options, sizes every slot, binds and starts the service thread.
  Status Start(const LivePageOptions& options, const LivePageRig& rig);
  /// Frame thread: offers a frame. Returns false when it was not taken (too soon after the
  /// last one, or the service thread still holds the slot). Never blocks or allocates.
  /// `image` and `deformed_xyz` may be null.
  bool Publish(const LiveSnapshot& snap, const GrayView* image, const float* deformed_xyz);
  /// The requests that arrived since the last call (LivePageRequest bits), cleared.
  uint32_t TakeRequests() { return requests_.exchange(0, std::memory_order_acq_rel); }
  /// Stops the thread and closes every connection (idempotent).
  void Stop();

  /// The page's address with its token, e.g. http://127.0.0.1:8080/?token=ab12...
  const std::string& url() const { return url_; }
  int port() const;
  /// Frames published / WebSocket messages sent / clients refused, for the summary.
  uint64_t published() const { return published_.load(std::memory_order_relaxed); }
  uint64_t messages_sent() const;
  uint64_t clients_refused() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  std::atomic<uint32_t> requests_{0};
  std::atomic<uint64_t> published_{0};
  std::string url_;
};

}  // namespace myoface::http
