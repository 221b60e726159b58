#pragma once
// RunOptions: every setting of `myoface run`, filled from a TOML config file first and
// then from the command line (which overrides it). Host-side: std::string is fine here,
// it is parsed once at start-up.
#include <string>
#include <vector>

#include "myoface/core/status.h"

namespace myoface::run {

/// One UDP destination.
struct UdpTarget {
  std::string host;          ///< Name or address.
  int port = 0;              ///< 1..65535.
  std::string protocol = "myoface";  ///< myoface | vmc | openseeface | ifacialmocap.
};

/// Most frames `--calibrate-neutral` / calibration.neutral_frames may ask for (the window
/// of landmark frames is allocated at start-up).
constexpr int kMaxCalibrateNeutralFrames = 10000;

/// What to do when a camera disappears or fails.
enum class SourceLossPolicy { kRetry, kStop };

/// All options of `myoface run`.
struct RunOptions {
  // input (exactly one of camera / input / landmarks; none = camera 0 if present)
  std::string camera;        ///< Index ("0") or libcamera id; "" = not chosen.
  bool camera_given = false;
  std::string input;         ///< Image file, directory, glob or .y4m clip.
  std::string landmarks;     ///< .csv or .pts landmark file (skips detection).
  int camera_width = 640, camera_height = 480;
  double camera_fps = 30;
  int max_width = 1920, max_height = 1080;  ///< Largest accepted frame.

  std::string rig;           ///< .myo or rig JSON; "" = the compiled-in default rig.

  // calibration
  int calibrate_neutral = 0; ///< First N valid frames are the person's neutral.
  std::string calibration;   ///< Saved calibration file to load.

  // sinks
  std::vector<UdpTarget> udp;
  std::string record_csv;
  std::string record_landmarks;
  std::string fap;
  std::string preview_dir;
  int preview_every = 30;
  bool send_landmarks = false;  ///< Include /myoface/landmarks in the myoface stream.
  // live page (docs/live-page.md); the same defaults as http::LivePageOptions
  std::string http_listen;   ///< "HOST:PORT"; empty = no page.
  bool http_allow_remote = false;
  std::string http_token;
  double http_fps = 10;
  int http_max_clients = 4;
  int http_calibrate_frames = 30;
  std::string vmc_names = "vrm0";  ///< VMC blend-shape names: vrm0 | vrm1 | arkit.
  bool vmc_root_position = false;  ///< VMC: also send the head's image offset as /VMC/Ext/Root/Pos.

  // solver
  bool smoothing = true;
  double min_cutoff = 1.0;   ///< One Euro filter: Hz.
  double beta = 0.05;        ///< One Euro filter: speed coefficient.
  double hold_seconds = 1.0; ///< Keep the last valid state this long, then decay to neutral.
  std::string method = "lsq";  ///< lsq | eq4 (the seed paper's eq. (4) baseline).

  // detector
  /// Landmark model, dlib .dat or compact .myl; empty = platform::DefaultLandmarkModel()
  /// (the installed compact model, else Debian's dlib model).
  std::string dlib_model;
  int redetect_every = 30;

  // run loop
  int threads = 1;           ///< 1 = single-threaded; 2..4 = pipelined stages.
  /// Pipelined runs on a file input: detect scheduled re-detection frames ahead on
  /// another thread from a second reader of the file (detect_ahead_stage.h).
  bool detect_ahead = true;
  long max_frames = 0;       ///< 0 = until the input ends / a signal.
  bool quiet = false;
  double status_every_s = 1.0;
  SourceLossPolicy on_source_loss = SourceLossPolicy::kRetry;
  int retry_max = 10;        ///< Reopen attempts before giving up (kRetry).
  double retry_backoff_s = 0.5;  ///< First back-off; doubles per attempt, capped at 8 s.
  bool realtime = false;     ///< Pace file inputs at their frame times (as a camera would deliver them).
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
