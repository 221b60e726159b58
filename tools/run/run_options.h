#pragma once
// RunOptions: every setting of `myoface run`, filled from a TOML config file first and
// then from the command line (which overrides it). Host-side: std::string is fine here,
// it is parsed once at start-up.
#include <string>
#include <vector>

#include "myoface/core/status.h"
#include "myoface/platform/http/live_page_server.h"
#include "myoface/platform/input/dlib_landmark_detector.h"
#include "myoface/platform/input/frame_source_factory.h"
#include "myoface/platform/sinks/protocol.h"
#include "myoface/platform/sinks/retarget.h"
#include "myoface/solver/solver_config.h"

namespace myoface::run {

/// One UDP destination.
struct UdpTarget {
  std::string host;  ///< Name or address.
  int port = 0;      ///< 1..65535.
  sinks::Protocol protocol = sinks::Protocol::kMyoface;
};

/// Most frames `--calibrate-neutral` / calibration.neutral_frames may ask for (the window
/// of landmark frames is allocated at start-up).
constexpr int kMaxCalibrateNeutralFrames = 10000;

/// What to do when a camera disappears or fails.
enum class SourceLossPolicy { kRetry, kStop };

/// Threads a run can use: 1 = everything on the calling thread; 2 = capture + landmarks
/// on a second one (the detect-ahead and background detection threads come on top).
constexpr int kMaxRunThreads = 2;

/// All options of `myoface run`. Each is declared once in run_option_schema.cpp (name,
/// key, range, help); the defaults here are the library structs' own wherever a library
/// struct has the setting, so a library default and `myoface run` cannot disagree.
struct RunOptions {
  // input (exactly one of camera / input / landmarks; none = camera 0 if present)
  std::string camera;  ///< Index ("0") or libcamera id; "" = not chosen.
  bool camera_given = false;
  std::string input;      ///< Image file, directory, glob or .y4m clip.
  std::string landmarks;  ///< .csv or .pts landmark file (skips detection).
  int camera_width = platform::FrameSourceOptions{}.width;
  int camera_height = platform::FrameSourceOptions{}.height;
  double camera_fps = platform::FrameSourceOptions{}.fps;
  int max_width = platform::FrameSourceOptions{}.max_width;  ///< Largest accepted frame.
  int max_height = platform::FrameSourceOptions{}.max_height;

  std::string rig;  ///< .myo or rig JSON; "" = the compiled-in default rig.

  // calibration
  int calibrate_neutral = 0;  ///< First N valid frames are the person's neutral.
  std::string calibration;    ///< Saved calibration file to load.

  // sinks
  std::vector<UdpTarget> udp;
  std::string record_csv;
  std::string record_landmarks;
  std::string fap;
  std::string preview_dir;
  int preview_every = 30;
  bool send_landmarks = false;  ///< Include /myoface/landmarks in the myoface stream.
  /// The myoface stream's /myoface/muscles as c / far bound (1 = far bound).
  bool normalised_contractions = false;
  // live page (docs/live-page.md)
  std::string http_listen;  ///< "HOST:PORT"; empty = no page.
  bool http_allow_remote = http::LivePageOptions{}.allow_remote;
  std::string http_token;
  double http_fps = http::LivePageOptions{}.max_fps;
  int http_max_clients = http::LivePageOptions{}.max_clients;
  int http_calibrate_frames = 30;
  sinks::VmcNames vmc_names = sinks::VmcNames::kVrm0;  ///< VMC blend-shape names.
  bool vmc_root_position = false;  ///< VMC: also send the head's image offset as /VMC/Ext/Root/Pos.

  // solver
  bool smoothing = SolverConfig{}.smoothing.enabled;
  float min_cutoff = SolverConfig{}.smoothing.min_cutoff_hz;  ///< One Euro filter: Hz.
  float beta = SolverConfig{}.smoothing.beta;  ///< One Euro filter: speed coefficient.
  /// Keep the last valid state this long, then decay to neutral.
  float hold_seconds = SolverConfig{}.hold_time_s;
  SolverMethod method = SolverConfig{}.method;

  // detector
  /// Landmark model, dlib .dat or compact .myl; empty = platform::DefaultLandmarkModel()
  /// (the installed compact model, else Debian's dlib model).
  std::string dlib_model;
  int redetect_every = platform::kDefaultRedetectEvery;

  // run loop
  int threads = 1;  ///< 1 = single-threaded; 2 = pipelined (kMaxRunThreads).
  /// Pipelined runs on a file input: detect scheduled re-detection frames ahead on
  /// another thread from a second reader of the file (detect_ahead_stage.h).
  bool detect_ahead = true;
  /// Pipelined runs: SCHED_FIFO priority of the frame path's two threads (0 = normal
  /// scheduling; PipelineConfig::rt_priority).
  int rt_priority = 0;
  long max_frames = 0;  ///< 0 = until the input ends / a signal.
  bool quiet = false;
  double status_every_s = 1.0;
  SourceLossPolicy on_source_loss = SourceLossPolicy::kRetry;
  int retry_max = 10;            ///< Reopen attempts before giving up (kRetry).
  double retry_backoff_s = 0.5;  ///< First back-off; doubles per attempt, capped at 8 s.
  bool realtime =
      false;  ///< Pace file inputs at their frame times (as a camera would deliver them).
};

/// Reads a TOML config file into `opts` (keys absent from the file keep their values).
/// Unknown keys, wrong types and out-of-range values are errors naming the key.
Status LoadRunConfig(const std::string& path, RunOptions* opts);

/// Checks cross-field consistency and ranges after command line + config are merged.
Status ValidateRunOptions(const RunOptions& opts);

/// Parses "HOST:PORT" (IPv6 as "[addr]:port") into host and port; port 0 (any free port,
/// for a server) only with allow_any_port.
Status ParseHostPort(const std::string& text, std::string* host, int* port,
                     bool allow_any_port = false);

}  // namespace myoface::run
