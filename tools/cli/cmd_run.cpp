// `myoface run`: the main job. Frame source -> landmarks -> solver -> deformation ->
// sinks (UDP in three protocols, CSV, FAP, preview PNGs). See docs/architecture.md.
//
// Exit codes (docs/robustness.md): 0 the input ended / --max-frames reached; 1 a runtime
// failure (source lost for good, a fatal error on a file input, no frame of a finite
// input could be read); 2 a usage or configuration error (nothing ran); 128 + signal
// when stopped by one after a clean shutdown (130 SIGINT, 143 SIGTERM, 129 SIGHUP,
// 142 SIGALRM; run_signals.h).
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "command.h"
#include "output_paths.h"
#include "myoface/platform/input/camera_source.h"
#include "myoface/platform/input/dlib_landmark_detector.h"
#include "rig_loading.h"
#include "run_loop.h"
#include "run_options.h"
#include "run_signals.h"

namespace {

using myoface::Status;
using myoface::run::RunOptions;

volatile std::sig_atomic_t g_stop = 0;  // the first stop signal's number (run_signals.h)

struct RunArgs {
  RunOptions opts;
  std::string config;
  std::vector<std::string> udp;
  std::vector<std::string> protocols;
  std::string smoothing = "on";
  std::string detect_ahead = "on";
  std::string on_source_loss;
  bool check_config = false;
};

// `--check-config`: what would run, printed after every check that needs no device
// (config keys, option values, the rig), like `nginx -t`: a service's config can be
// validated before `systemctl restart`.
int PrintCheckedConfig(const RunOptions& o) {
  std::string input = "camera 0 if one exists (no input configured)";
  if (o.camera_given) input = "camera " + o.camera;
  if (!o.input.empty()) input = "file " + o.input;
  if (!o.landmarks.empty()) input = "landmarks " + o.landmarks;
  std::printf("myoface run: configuration OK\n  input: %s\n  rig: %s\n", input.c_str(),
              o.rig.empty() ? "default (compiled in)" : o.rig.c_str());
  for (const auto& t : o.udp)
    std::printf("  udp: %s:%d (%s%s%s)\n", t.host.c_str(), t.port, t.protocol.c_str(),
                t.protocol == "vmc" ? ", names " : "", t.protocol == "vmc" ? o.vmc_names.c_str() : "");
  if (!o.record_csv.empty()) std::printf("  record: %s\n", o.record_csv.c_str());
  if (!o.fap.empty()) std::printf("  fap: %s\n", o.fap.c_str());
  if (!o.preview_dir.empty()) std::printf("  preview: %s\n", o.preview_dir.c_str());
  std::printf("  threads: %d%s, smoothing: %s\n", o.threads,
              o.threads >= 2 && !o.detect_ahead ? " (no detect-ahead)" : "",
              o.smoothing ? "on" : "off");
  return myoface::cli::kExitOk;
}

// A signal that arrived during start-up (config, rig, model loading): nothing ran yet.
bool StoppedDuringStartUp(int* status) {
  if (g_stop == 0) return false;
  std::fprintf(stderr, "myoface run: stopped by signal %d before the first frame\n",
               static_cast<int>(g_stop));
  *status = myoface::run::ExitStatusForSignal(g_stop);
  return true;
}

int Execute(RunArgs& a, CLI::App* cmd) {
  using namespace myoface::cli;
  // First of all: a signal from here on ends the run cleanly with 128 + signal.
  myoface::run::InstallRunSignals(&g_stop);
  int stopped_status = 0;
  RunOptions& o = a.opts;
  // The config file is read first into a fresh options struct; then every option given on
  // the command line is applied over it.
  if (!a.config.empty()) {
    RunOptions from_file;
    Status st = myoface::run::LoadRunConfig(a.config, &from_file);
    if (!st.ok()) {
      std::fprintf(stderr, "myoface run: %s\n", st.message());
      return kExitUsage;
    }
    RunOptions cli = o;
    o = from_file;
    auto given = [&](const char* name) { return cmd->count(name) > 0; };
    if (given("--camera")) { o.camera = cli.camera; o.camera_given = true; }
    if (given("--input")) o.input = cli.input;
    if (given("--landmarks")) o.landmarks = cli.landmarks;
    if (given("--rig")) o.rig = cli.rig;
    if (given("--calibrate-neutral")) o.calibrate_neutral = cli.calibrate_neutral;
    if (given("--calibration")) o.calibration = cli.calibration;
    if (given("--record")) o.record_csv = cli.record_csv;
    if (given("--record-landmarks")) o.record_landmarks = cli.record_landmarks;
    if (given("--fap")) o.fap = cli.fap;
    if (given("--preview")) o.preview_dir = cli.preview_dir;
    if (given("--preview-every")) o.preview_every = cli.preview_every;
    if (given("--send-landmarks")) o.send_landmarks = cli.send_landmarks;
    if (given("--http")) o.http_listen = cli.http_listen;
    if (given("--http-allow-remote")) o.http_allow_remote = cli.http_allow_remote;
    if (given("--http-token")) o.http_token = cli.http_token;
    if (given("--http-fps")) o.http_fps = cli.http_fps;
    if (given("--http-clients")) o.http_max_clients = cli.http_max_clients;
    if (given("--http-calibrate-frames")) o.http_calibrate_frames = cli.http_calibrate_frames;
    if (given("--vmc-names")) o.vmc_names = cli.vmc_names;
    if (given("--vmc-root-position")) o.vmc_root_position = cli.vmc_root_position;
    if (given("--min-cutoff")) o.min_cutoff = cli.min_cutoff;
    if (given("--beta")) o.beta = cli.beta;
    if (given("--hold")) o.hold_seconds = cli.hold_seconds;
    if (given("--method")) o.method = cli.method;
    if (given("--landmark-model")) o.dlib_model = cli.dlib_model;
    if (given("--redetect-every")) o.redetect_every = cli.redetect_every;
    if (given("--threads")) o.threads = cli.threads;
    if (given("--max-frames")) o.max_frames = cli.max_frames;
    if (given("--realtime")) o.realtime = cli.realtime;
    if (given("--quiet")) o.quiet = cli.quiet;
    if (given("--width")) o.camera_width = cli.camera_width;
    if (given("--height")) o.camera_height = cli.camera_height;
    if (given("--fps")) o.camera_fps = cli.camera_fps;
    if (given("--retry-max")) o.retry_max = cli.retry_max;
    if (given("--retry-backoff")) o.retry_backoff_s = cli.retry_backoff_s;
    if (given("--status-every")) o.status_every_s = cli.status_every_s;
    if (given("--smoothing")) o.smoothing = a.smoothing == "on";
    if (given("--detect-ahead")) o.detect_ahead = a.detect_ahead == "on";
    if (!a.udp.empty()) o.udp.clear();
  } else {
    o.smoothing = a.smoothing == "on";
    o.detect_ahead = a.detect_ahead == "on";
  }
  if (cmd->count("--camera")) o.camera_given = true;
  if (o.camera_given && o.camera.empty()) o.camera = "0";
  if (!a.on_source_loss.empty())
    o.on_source_loss = a.on_source_loss == "stop" ? myoface::run::SourceLossPolicy::kStop
                                                  : myoface::run::SourceLossPolicy::kRetry;
  // --udp HOST:PORT, each with the --protocol at the same position (or the last one given,
  // or myoface when none).
  for (std::size_t i = 0; i < a.udp.size(); ++i) {
    myoface::run::UdpTarget t;
    Status st = myoface::run::ParseHostPort(a.udp[i], &t.host, &t.port);
    if (!st.ok()) {
      std::fprintf(stderr, "myoface run: --udp %s\n", st.message());
      return kExitUsage;
    }
    if (i < a.protocols.size()) t.protocol = a.protocols[i];
    else if (!a.protocols.empty()) t.protocol = a.protocols.back();
    o.udp.push_back(t);
  }
  // --protocol only says what an --udp sends: without one it would do nothing.
  if (a.protocols.size() > a.udp.size()) {
    std::fprintf(stderr,
                 a.udp.empty() ? "myoface run: --protocol needs an --udp HOST:PORT to apply to\n"
                               : "myoface run: more --protocol than --udp options\n");
    return kExitUsage;
  }
  Status st = myoface::run::ValidateRunOptions(o);
  if (!st.ok()) {
    std::fprintf(stderr, "myoface run: %s\n", st.message());
    return kExitUsage;
  }
  // No input named: camera 0 if there is one, else say how to give an input.
  if (!a.check_config && !o.camera_given && o.input.empty() && o.landmarks.empty()) {
    std::vector<myoface::platform::CameraInfo> cams;
    if (myoface::platform::CameraSupportBuiltIn() && myoface::platform::ListCameras(&cams).ok() && !cams.empty()) {
      o.camera = "0";
      o.camera_given = true;
    } else {
      std::fprintf(stderr,
                   "myoface run: no input given and no camera found.\n"
                   "  give one of: --camera INDEX|ID, --input FILE|DIR|GLOB|clip.y4m, "
                   "--landmarks file.csv|file.pts\n");
      return kExitUsage;
    }
  }

  // Before any output is opened (a truncating open destroyed an input named again).
  st = CheckOutputPaths({{"--input", o.input}, {"--landmarks", o.landmarks}, {"--config", a.config},
                         {"--rig", o.rig}, {"--calibration", o.calibration}},
                        {{"--record", o.record_csv}, {"--record-landmarks", o.record_landmarks},
                         {"--fap", o.fap}});
  if (!st.ok()) {
    std::fprintf(stderr, "myoface run: %s\n", st.message());
    return kExitUsage;
  }
  myoface::rigc::LoadedRig rig;
  st = myoface::cli::LoadCommandRig(o.rig, &rig);
  if (!st.ok()) {
    std::fprintf(stderr, "myoface run: %s\n", st.message());
    return kExitUsage;
  }
  if (a.check_config) return PrintCheckedConfig(o);
  if (StoppedDuringStartUp(&stopped_status)) return stopped_status;
  myoface::run::RunLoop loop;
  st = loop.Init(o, *rig.rig());  // loads the landmark model: seconds
  if (!st.ok()) {
    if (StoppedDuringStartUp(&stopped_status)) return stopped_status;  // e.g. an interrupted open
    std::fprintf(stderr, "myoface run: %s\n", st.message());
    return st.code() == myoface::StatusCode::kInvalidArgument ? kExitUsage : kExitError;
  }

  // A signal during Init is seen by Run() before the first frame: the outputs are then
  // closed whole (a FAP header, an empty record with its header) and the summary printed.
  myoface::run::RunEnd end = loop.Run(&g_stop);
  // --quiet: errors only. An output on standard output ("-") keeps it for the data.
  const bool data_on_stdout = o.record_csv == "-" || o.record_landmarks == "-" || o.fap == "-";
  if (!o.quiet) loop.PrintSummary(data_on_stdout ? stderr : stdout);
  loop.CloseOutputs();  // whole files, and their last flush's errors counted below
  std::fflush(stdout);
  // A stop signal decides the status whatever the loop saw last: an interrupted read of
  // stdin ends the input early, and that is the signal's doing, not the input's end.
  if (g_stop != 0) return myoface::run::ExitStatusForSignal(g_stop);
  // Every requested output whole: one that never opened or lost rows fails the run.
  const bool outputs_ok = loop.OutputErrors() == 0;
  if (!outputs_ok)
    std::fprintf(stderr, "myoface run: %llu output error(s): a requested output is missing or "
                 "lost data (see above)\n", static_cast<unsigned long long>(loop.OutputErrors()));
  switch (end) {
    case myoface::run::RunEnd::kInputEnded:
      if (loop.counters().frames == 0) {  // the job was not done
        std::fprintf(stderr, "myoface run: no frame of %s could be read\n",
                     !o.landmarks.empty() ? o.landmarks.c_str() : o.input.c_str());
        return kExitError;
      }
      return outputs_ok ? kExitOk : kExitError;
    case myoface::run::RunEnd::kMaxFrames: return outputs_ok ? kExitOk : kExitError;
    case myoface::run::RunEnd::kSignal: return kExitInterrupted;
    case myoface::run::RunEnd::kSourceLost:
    case myoface::run::RunEnd::kError:
      std::fprintf(stderr, "myoface run: %s\n", loop.end_status().message());
      return kExitError;
  }
  return kExitError;
}

void Setup(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<RunArgs>();
  RunOptions& o = args->opts;
  CLI::App* cmd = app.add_subcommand(
      "run", "Track a face and stream muscle contractions, head pose and expressions");
  cmd->add_option("--config", args->config, "TOML config file (command line overrides it)")
      ->check(CLI::ExistingFile);
  auto* in = cmd->add_option_group("input", "Where frames come from (one of)");
  in->add_option("--camera", o.camera, "Camera index or libcamera id (default: camera 0)")
      ->expected(0, 1);
  in->add_option("--input", o.input, "Image file, directory, glob, or .y4m video");
  in->add_option("--landmarks", o.landmarks, "Landmark file (.csv sequence or .pts), no detection");
  cmd->add_option("--width", o.camera_width, "Camera width")->capture_default_str();
  cmd->add_option("--height", o.camera_height, "Camera height")->capture_default_str();
  cmd->add_option("--fps", o.camera_fps, "Camera frame rate (also the rate of landmark files)")
      ->capture_default_str();
  myoface::cli::AddRigOption(cmd, &o.rig);
  cmd->add_option("--calibrate-neutral", o.calibrate_neutral,
                  "Take the first N frames with a face as the person's neutral");
  cmd->add_option("--calibration", o.calibration, "Load a saved calibration (myoface calibrate)");
  cmd->add_option("--udp", args->udp, "Stream to HOST:PORT (repeatable)");
  cmd->add_option("--protocol", args->protocols,
                  "Protocol of the --udp at the same position: myoface | vmc | openseeface | ifacialmocap")
      ->check(CLI::IsMember({"myoface", "vmc", "openseeface", "ifacialmocap"}));
  cmd->add_flag("--send-landmarks", o.send_landmarks, "Add /myoface/landmarks to the myoface stream");
  cmd->add_option("--vmc-names", o.vmc_names,
                  "VMC blend-shape names: vrm0 (VRM 0.x presets) | vrm1 (VRM 1.0) | arkit (ARKit-52, Perfect Sync)")
      ->check(CLI::IsMember({"vrm0", "vrm1", "arkit"}));
  cmd->add_flag("--vmc-root-position", o.vmc_root_position,
                "VMC: also send the face's image offset as /VMC/Ext/Root/Pos (moves the avatar)");
  cmd->add_option("--record", o.record_csv, "Write one CSV row per frame");
  cmd->add_option("--record-landmarks", o.record_landmarks, "Write the landmarks as CSV");
  cmd->add_option("--fap", o.fap, "Write an MPEG-4 FAP file");
  cmd->add_option("--http", o.http_listen,
                  "Serve the live page on HOST:PORT (e.g. 127.0.0.1:8080; docs/live-page.md)");
  cmd->add_flag("--http-allow-remote", o.http_allow_remote,
                "Let --http listen on an address other than loopback");
  cmd->add_option("--http-token", o.http_token,
                  "The page's access token (8..64 of [A-Za-z0-9_-]); empty: random, printed");
  cmd->add_option("--http-fps", o.http_fps, "Live page frames per second at most")
      ->check(CLI::Range(0.5, 60.0))->capture_default_str();
  cmd->add_option("--http-clients", o.http_max_clients, "Live page clients at once")
      ->check(CLI::Range(1, 16))->capture_default_str();
  cmd->add_option("--http-calibrate-frames", o.http_calibrate_frames,
                  "Frames the page's \"Calibrate neutral now\" takes as the neutral")
      ->check(CLI::Range(1, 10000))->capture_default_str();
  cmd->add_option("--preview", o.preview_dir, "Write preview PNGs into this directory");
  cmd->add_option("--preview-every", o.preview_every, "Preview every N frames")
      ->capture_default_str();
  cmd->add_option("--smoothing", args->smoothing, "One Euro smoothing on|off")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_option("--min-cutoff", o.min_cutoff, "One Euro minimum cut-off, Hz")->capture_default_str();
  cmd->add_option("--beta", o.beta, "One Euro speed coefficient")->capture_default_str();
  cmd->add_option("--hold", o.hold_seconds, "Hold the last face this long, then relax, s")
      ->capture_default_str();
  cmd->add_option("--method", o.method, "Solver: lsq (bounded least squares) | eq4 (the paper's)")
      ->check(CLI::IsMember({"lsq", "eq4"}))
      ->capture_default_str();
  cmd->add_option("--landmark-model,--dlib-model", o.dlib_model,
                  "68-point landmark model: compact .myl (myoface compile-landmarks) or dlib .dat "
                  "[default: " + myoface::platform::DefaultLandmarkModel() + "]");
  cmd->add_option("--redetect-every", o.redetect_every, "Full face detection every N frames")
      ->capture_default_str();
  cmd->add_option("--threads", o.threads, "1 = single-threaded, 2..4 = pipelined stages")
      ->check(CLI::Range(1, 4))
      ->capture_default_str();
  cmd->add_option("--detect-ahead", args->detect_ahead,
                  "With --threads >= 2 on a file: detect scheduled re-detection frames ahead "
                  "on another thread, on|off")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_flag("--realtime", o.realtime,
                "Pace a file input at its frame times (Y4M rate; --fps for images), as a camera would");
  cmd->add_option("--max-frames", o.max_frames, "Stop after N frames (0 = no limit)");
  cmd->add_option("--on-source-loss", args->on_source_loss, "retry | stop when the camera is lost")
      ->check(CLI::IsMember({"retry", "stop"}));
  cmd->add_option("--retry-max", o.retry_max, "Reopen attempts after a loss")->capture_default_str();
  cmd->add_option("--retry-backoff", o.retry_backoff_s, "First back-off, s (doubles, max 8 s)")
      ->capture_default_str();
  cmd->add_option("--status-every", o.status_every_s, "Log line interval when not on a TTY, s")
      ->capture_default_str();
  cmd->add_flag("--quiet,-q", o.quiet, "No status line");
  cmd->add_flag("--check-config", args->check_config,
                "Check the configuration and the rig, print what would run, and exit (0 = OK, "
                "2 = error)");
  cmd->callback([args, cmd, exit_code] { *exit_code = Execute(*args, cmd); });
}

}  // namespace

MYOFACE_COMMAND("run", Setup);
