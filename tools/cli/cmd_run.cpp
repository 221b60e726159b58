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
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "command.h"
#include "myoface/platform/input/camera_source.h"
#include "myoface/platform/input/dlib_landmark_detector.h"
#include "myoface/platform/sinks/protocol.h"
#include "myoface/platform/sinks/record_file.h"
#include "myoface/platform/sinks/retarget.h"
#include "output_paths.h"
#include "rig_loading.h"
#include "run_loop.h"
#include "run_option_needs.h"
#include "run_option_schema.h"
#include "run_options.h"
#include "run_signals.h"

namespace {

using myoface::Status;
using myoface::run::RunOptions;

volatile std::sig_atomic_t g_stop = 0;  // the first stop signal's number (run_signals.h)

struct RunArgs {
  RunOptions opts;  // the command line's values (over RunOptions' defaults)
  std::string config;
  std::vector<std::string> udp;
  std::vector<std::string> protocols;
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
    std::printf(
        "  udp: %s:%d (%s%s%s)\n", t.host.c_str(), t.port, myoface::sinks::ProtocolName(t.protocol),
        t.protocol == myoface::sinks::Protocol::kVmc ? ", names " : "",
        t.protocol == myoface::sinks::Protocol::kVmc ? myoface::sinks::VmcNamesName(o.vmc_names)
                                                     : "");
  if (!o.record_csv.empty()) std::printf("  record: %s\n", o.record_csv.c_str());
  if (!o.fap.empty()) std::printf("  fap: %s\n", o.fap.c_str());
  if (!o.preview_dir.empty()) std::printf("  preview: %s\n", o.preview_dir.c_str());
  std::printf("  threads: %d%s, smoothing: %s\n", o.threads,
              o.threads >= 2 && !o.detect_ahead ? " (no detect-ahead)" : "",
              o.smoothing ? "on" : "off");
  // Then every setting in effect, as `key = value  (--option)`, straight from the schema.
  std::size_t n = 0;
  const myoface::run::OptionSpec* specs = myoface::run::RunOptionSchema(&n);
  for (std::size_t i = 0; i < n; ++i) {
    const myoface::run::OptionSpec& s = specs[i];
    std::printf("  %s = %s%s%s%s\n", s.key ? s.key : "", myoface::run::FormatOption(s, o).c_str(),
                s.cli ? "  (" : "", s.cli ? myoface::run::PrimaryCliName(s).c_str() : "",
                s.cli ? ")" : "");
  }
  return myoface::cli::kExitOk;
}

// Options that only qualify another (run_option_needs.h), set away from their default
// without what they need: given on the command line, a usage error (false); from the
// config file, a note (a service's file keeps the settings of what is switched off).
bool CheckOptionNeeds(const RunOptions& o, const std::string& config, const CLI::App* cmd) {
  std::size_t n = 0;
  const myoface::run::OptionNeed* needs = myoface::run::RunOptionNeeds(&n);
  for (std::size_t i = 0; i < n; ++i) {
    const myoface::run::OptionNeed& need = needs[i];
    const myoface::run::OptionSpec* spec = myoface::run::FindOptionSpec(need.key);
    if (spec == nullptr || need.met(o) || !myoface::run::OptionIsSet(*spec, o)) continue;
    const std::string cli = myoface::run::PrimaryCliName(*spec);
    if (cmd->count(cli) > 0) {
      std::fprintf(stderr, "myoface run: %s does nothing without %s\n", cli.c_str(), need.needs);
      return false;
    }
    if (!o.quiet)
      std::fprintf(stderr, "myoface run: note: %s in %s does nothing without %s\n", need.key,
                   config.c_str(), need.needs);
  }
  return true;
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
  myoface::run::SetEmergencyFlush(&myoface::sinks::RecordFile::EmergencyFlushAll);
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
    // Command line over file over default: every option given on the command line is
    // copied over the file's values (the schema says where each one lives).
    const RunOptions cli = o;
    o = from_file;
    std::size_t n = 0;
    const myoface::run::OptionSpec* specs = myoface::run::RunOptionSchema(&n);
    for (std::size_t i = 0; i < n; ++i) {
      const myoface::run::OptionSpec& s = specs[i];
      if (s.cli != nullptr && cmd->count(myoface::run::PrimaryCliName(s)) > 0)
        myoface::run::CopyOption(s, cli, &o);
    }
    if (!a.udp.empty()) o.udp.clear();
  }
  if (cmd->count("--camera")) o.camera_given = true;
  if (o.camera_given && o.camera.empty()) o.camera = "0";
  // --udp HOST:PORT, each with the --protocol at the same position (or the last one given,
  // or myoface when none).
  for (std::size_t i = 0; i < a.udp.size(); ++i) {
    myoface::run::UdpTarget t;
    Status st = myoface::run::ParseHostPort(a.udp[i], &t.host, &t.port);
    if (!st.ok()) {
      std::fprintf(stderr, "myoface run: --udp %s\n", st.message());
      return kExitUsage;
    }
    const std::string* name = i < a.protocols.size() ? &a.protocols[i]
                              : !a.protocols.empty() ? &a.protocols.back()
                                                     : nullptr;
    if (name != nullptr)
      (void)myoface::sinks::ParseProtocol(name->c_str(), &t.protocol);  // CLI11 checked it
    o.udp.push_back(t);
  }
  // --protocol only says what an --udp sends: without one it would do nothing.
  if (a.protocols.size() > a.udp.size()) {
    std::fprintf(stderr, a.udp.empty()
                             ? "myoface run: --protocol needs an --udp HOST:PORT to apply to\n"
                             : "myoface run: more --protocol than --udp options\n");
    return kExitUsage;
  }
  Status st = myoface::run::ValidateRunOptions(o);
  if (!st.ok()) {
    std::fprintf(stderr, "myoface run: %s\n", st.message());
    return kExitUsage;
  }
  if (!CheckOptionNeeds(o, a.config, cmd)) return kExitUsage;
  // No input named: camera 0 if there is one, else say how to give an input.
  if (!a.check_config && !o.camera_given && o.input.empty() && o.landmarks.empty()) {
    std::vector<myoface::platform::CameraInfo> cams;
    if (myoface::platform::CameraSupportBuiltIn() && myoface::platform::ListCameras(&cams).ok() &&
        !cams.empty()) {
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
  st = CheckOutputPaths(
      {{"--input", o.input},
       {"--landmarks", o.landmarks},
       {"--config", a.config},
       {"--rig", o.rig},
       {"--calibration", o.calibration}},
      {{"--record", o.record_csv}, {"--record-landmarks", o.record_landmarks}, {"--fap", o.fap}});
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
  loop.set_stop_flag(&g_stop);    // an input that waits for its first bytes gives up on a stop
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
    std::fprintf(stderr,
                 "myoface run: %llu output error(s): a requested output is missing or "
                 "lost data (see above)\n",
                 static_cast<unsigned long long>(loop.OutputErrors()));
  switch (end) {
    case myoface::run::RunEnd::kInputEnded:
      if (loop.counters().frames == 0) {  // the job was not done
        std::fprintf(stderr, "myoface run: no frame of %s could be read\n",
                     !o.landmarks.empty() ? o.landmarks.c_str() : o.input.c_str());
        return kExitError;
      }
      return outputs_ok ? kExitOk : kExitError;
    case myoface::run::RunEnd::kMaxFrames:
      return outputs_ok ? kExitOk : kExitError;
    case myoface::run::RunEnd::kSignal:
      return kExitInterrupted;
    case myoface::run::RunEnd::kSourceLost:
    case myoface::run::RunEnd::kError:
      std::fprintf(stderr, "myoface run: %s\n", loop.end_status().message());
      return kExitError;
  }
  return kExitError;
}

// A number within a spec's range; the message names the config key too, so the command
// line and the file say the same thing about the same setting.
CLI::Validator RangeOf(const myoface::run::OptionSpec& s) {
  char range[96];
  std::snprintf(range, sizeof range, "%g..%g", s.lo, s.hi);
  const double lo = s.lo, hi = s.hi;
  const std::string key = s.key ? s.key : "", shown = range;
  return CLI::Validator(
      [lo, hi, key, shown](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0') return "'" + text + "' is not a number";
        if (!(v >= lo && v <= hi)) return key + " = " + text + ": must be " + shown;
        return std::string();
      },
      "in " + shown);
}

// Every option of the schema on the command line: its type, range or choices, help text
// and default (shown by --help) from its one declaration.
void AddSchemaOptions(CLI::App* cmd, RunOptions* o) {
  using myoface::run::OptionKind;
  using myoface::run::OptionSpec;
  CLI::Option_group* input = cmd->add_option_group("input", "Where frames come from (one of)");
  std::size_t n = 0;
  const OptionSpec* specs = myoface::run::RunOptionSchema(&n);
  for (std::size_t i = 0; i < n; ++i) {
    const OptionSpec& s = specs[i];
    if (s.cli == nullptr) continue;
    CLI::App* where = s.group != nullptr ? static_cast<CLI::App*>(input) : cmd;
    const std::string name = s.cli;
    std::string help = s.key ? std::string(s.help) + " [" + s.key + "]" : std::string(s.help);
    if (s.key != nullptr && std::string(s.key) == "detector.model")
      help += " [default: " + myoface::platform::DefaultLandmarkModel() + "]";
    CLI::Option* opt = nullptr;
    switch (s.kind) {
      case OptionKind::kString:
        opt = where->add_option(name, *static_cast<std::string*>(s.field(*o)), help);
        break;
      case OptionKind::kInt:
        opt = where->add_option(name, *static_cast<int*>(s.field(*o)), help)->check(RangeOf(s));
        break;
      case OptionKind::kLong:
        opt = where->add_option(name, *static_cast<long*>(s.field(*o)), help)->check(RangeOf(s));
        break;
      case OptionKind::kFloat:
        opt = where->add_option(name, *static_cast<float*>(s.field(*o)), help)->check(RangeOf(s));
        break;
      case OptionKind::kDouble:
        opt = where->add_option(name, *static_cast<double*>(s.field(*o)), help)->check(RangeOf(s));
        break;
      case OptionKind::kFlag:
        where->add_flag(name, *static_cast<bool*>(s.field(*o)), help);
        continue;  // a flag has no default to show
      case OptionKind::kOnOff: {
        bool* field = static_cast<bool*>(s.field(*o));
        opt = where
                  ->add_option_function<std::string>(
                      name, [field](const std::string& v) { *field = v == "on"; }, help)
                  ->check(CLI::IsMember({"on", "off"}))
                  ->default_str(*field ? "on" : "off");
        break;
      }
      case OptionKind::kChoice: {
        std::vector<std::string> names;
        for (int c = 0; s.choices[c] != nullptr; ++c) names.push_back(s.choices[c]);
        opt = where
                  ->add_option_function<std::string>(
                      name,
                      [&s, o](const std::string& v) {
                        for (int c = 0; s.choices[c] != nullptr; ++c)
                          if (v == s.choices[c]) s.set_choice(*o, c);
                      },
                      help)
                  ->check(CLI::IsMember(names))
                  ->default_str(myoface::run::FormatOption(s, *o));
        break;
      }
    }
    if (opt == nullptr) continue;
    if (s.kind == OptionKind::kInt || s.kind == OptionKind::kLong || s.kind == OptionKind::kFloat ||
        s.kind == OptionKind::kDouble)
      opt->capture_default_str();
    // `--camera` alone means camera 0.
    if (name == "--camera") opt->expected(0, 1);
  }
}

void Setup(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<RunArgs>();
  RunOptions& o = args->opts;
  CLI::App* cmd = app.add_subcommand(
      "run", "Track a face and stream muscle contractions, head pose and expressions");
  cmd->add_option("--config", args->config, "TOML config file (command line overrides it)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--udp", args->udp, "Stream to HOST:PORT (repeatable)");
  cmd->add_option(
         "--protocol", args->protocols,
         "Protocol of the --udp at the same position: myoface | vmc | openseeface | ifacialmocap")
      ->check(CLI::IsMember({"myoface", "vmc", "openseeface", "ifacialmocap"}));
  AddSchemaOptions(cmd, &o);
  cmd->add_flag("--check-config", args->check_config,
                "Check the configuration and the rig, print what would run, and exit (0 = OK, "
                "2 = error)");
  cmd->callback([args, cmd, exit_code] { *exit_code = Execute(*args, cmd); });
}

}  // namespace

MYOFACE_COMMAND("run", Setup);
