// TOML config for `myoface run` (toml++). The file mirrors the command line: every
// option has a key, and the command line overrides the file. Table-driven so that every
// key has exactly one type and one range, and every error names the key.
#include <cmath>
#include <cstdio>
#include <set>
#include <string>

#include <toml++/toml.h>

#include "myoface/platform/input/frame_source_factory.h"
#include "myoface/runtime/whole_file.h"
#include "run_options.h"
#include "toml_key_depth.h"

namespace myoface::run {
namespace {

enum class Kind { kString, kInt, kLong, kDouble, kBool };

struct Key {
  const char* path;  // "section.key"
  Kind kind;
  void* field;
  double lo, hi;     // numeric range (inclusive)
};

std::string NodeTypeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "string";
    case toml::node_type::integer: return "integer";
    case toml::node_type::floating_point: return "float";
    case toml::node_type::boolean: return "boolean";
    case toml::node_type::table: return "table";
    case toml::node_type::array: return "array";
    default: return "other";
  }
}

Status SetKey(const std::string& file, const Key& k, const toml::node& n) {
  auto wrong = [&](const char* want) {
    return Status::Error(StatusCode::kInvalidArgument, "%s: key '%s' must be %s, got %s",
                         file.c_str(), k.path, want, NodeTypeName(n).c_str());
  };
  auto range = [&](double v) {
    if (!(v >= k.lo && v <= k.hi))
      return Status::Error(StatusCode::kInvalidArgument,
                           "%s: key '%s' = %g is out of range [%g, %g]", file.c_str(), k.path, v,
                           k.lo, k.hi);
    return Status::Ok();
  };
  switch (k.kind) {
    case Kind::kString:
      if (!n.is_string()) return wrong("a string");
      *static_cast<std::string*>(k.field) = *n.value<std::string>();
      return Status::Ok();
    case Kind::kBool:
      if (!n.is_boolean()) return wrong("a boolean");
      *static_cast<bool*>(k.field) = *n.value<bool>();
      return Status::Ok();
    case Kind::kInt:
    case Kind::kLong: {
      if (!n.is_integer()) return wrong("an integer");
      int64_t v = *n.value<int64_t>();
      MYOFACE_RETURN_IF_ERROR(range(static_cast<double>(v)));
      if (k.kind == Kind::kInt) *static_cast<int*>(k.field) = static_cast<int>(v);
      else *static_cast<long*>(k.field) = static_cast<long>(v);
      return Status::Ok();
    }
    case Kind::kDouble: {
      if (!n.is_number()) return wrong("a number");
      double v = *n.value<double>();
      MYOFACE_RETURN_IF_ERROR(range(v));
      *static_cast<double*>(k.field) = v;
      return Status::Ok();
    }
  }
  return Status::Error(StatusCode::kInternal, "unhandled key kind");
}

}  // namespace

Status ParseHostPort(const std::string& text, std::string* host, int* port, bool allow_any_port) {
  std::string h, p;
  if (!text.empty() && text[0] == '[') {
    auto close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':')
      return Status::Error(StatusCode::kInvalidArgument,
                           "'%s': expected [IPv6]:PORT", text.c_str());
    h = text.substr(1, close - 1);
    p = text.substr(close + 2);
  } else {
    auto colon = text.rfind(':');
    if (colon == std::string::npos || colon == 0)
      return Status::Error(StatusCode::kInvalidArgument, "'%s': expected HOST:PORT",
                           text.c_str());
    h = text.substr(0, colon);
    p = text.substr(colon + 1);
  }
  char* end = nullptr;
  long v = std::strtol(p.c_str(), &end, 10);
  const long lowest = allow_any_port ? 0 : 1;
  if (p.empty() || *end != '\0' || v < lowest || v > 65535)
    return Status::Error(StatusCode::kInvalidArgument, "'%s': port must be %ld..65535",
                         text.c_str(), lowest);
  *host = h;
  *port = static_cast<int>(v);
  return Status::Ok();
}

Status LoadRunConfig(const std::string& path, RunOptions* o) {
  // Read with the checks of whole_file.h (a regular file, at most kMaxConfigFileBytes:
  // not /dev/zero, not a FIFO that never ends) and the key depth checked, then parsed.
  std::string text;
  Status read = ReadWholeFile(path, kMaxConfigFileBytes, &text);
  if (!read.ok()) return Status::Error(read.code(), "config %s", read.message());
  MYOFACE_RETURN_IF_ERROR(CheckTomlKeyDepth(text, path));
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    return Status::Error(StatusCode::kParseError, "%s:%u:%u: %.*s", path.c_str(),
                         static_cast<unsigned>(b.line), static_cast<unsigned>(b.column),
                         static_cast<int>(e.description().size()), e.description().data());
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::kIoError, "%s: %s", path.c_str(), e.what());
  }
  const double kBig = 1e9;
  std::string loss_policy;  // enumeration, converted after the table pass
  const Key keys[] = {
      {"input.camera", Kind::kString, &o->camera, 0, 0},
      {"input.file", Kind::kString, &o->input, 0, 0},
      {"input.landmarks", Kind::kString, &o->landmarks, 0, 0},
      {"input.width", Kind::kInt, &o->camera_width, 16, 8192},
      {"input.height", Kind::kInt, &o->camera_height, 16, 8192},
      {"input.fps", Kind::kDouble, &o->camera_fps, 1, 240},
      {"input.max_width", Kind::kInt, &o->max_width, 16, 8192},
      {"input.max_height", Kind::kInt, &o->max_height, 16, 8192},
      {"input.realtime", Kind::kBool, &o->realtime, 0, 0},
      {"rig.file", Kind::kString, &o->rig, 0, 0},
      {"calibration.neutral_frames", Kind::kInt, &o->calibrate_neutral, 0,
       kMaxCalibrateNeutralFrames},
      {"calibration.file", Kind::kString, &o->calibration, 0, 0},
      {"record.csv", Kind::kString, &o->record_csv, 0, 0},
      {"record.landmarks", Kind::kString, &o->record_landmarks, 0, 0},
      {"record.fap", Kind::kString, &o->fap, 0, 0},
      {"preview.dir", Kind::kString, &o->preview_dir, 0, 0},
      {"preview.every", Kind::kInt, &o->preview_every, 1, 1000000},
      {"stream.landmarks", Kind::kBool, &o->send_landmarks, 0, 0},
      {"http.listen", Kind::kString, &o->http_listen, 0, 0},
      {"http.allow_remote", Kind::kBool, &o->http_allow_remote, 0, 0},
      {"http.token", Kind::kString, &o->http_token, 0, 0},
      {"http.fps", Kind::kDouble, &o->http_fps, 0.5, 60},
      {"http.max_clients", Kind::kInt, &o->http_max_clients, 1, 16},
      {"http.calibrate_frames", Kind::kInt, &o->http_calibrate_frames, 1, 10000},
      {"stream.vmc_names", Kind::kString, &o->vmc_names, 0, 0},
      {"stream.vmc_root_position", Kind::kBool, &o->vmc_root_position, 0, 0},
      {"solver.smoothing", Kind::kBool, &o->smoothing, 0, 0},
      {"solver.min_cutoff", Kind::kDouble, &o->min_cutoff, 1e-3, 1000},
      {"solver.beta", Kind::kDouble, &o->beta, 0, 1000},
      {"solver.hold_seconds", Kind::kDouble, &o->hold_seconds, 0, 3600},
      {"solver.method", Kind::kString, &o->method, 0, 0},
      {"detector.model", Kind::kString, &o->dlib_model, 0, 0},
      {"detector.redetect_every", Kind::kInt, &o->redetect_every, 1, 100000},
      {"run.threads", Kind::kInt, &o->threads, 1, 4},
      {"run.detect_ahead", Kind::kBool, &o->detect_ahead, 0, 0},
      {"run.max_frames", Kind::kLong, &o->max_frames, 0, kBig},
      {"run.quiet", Kind::kBool, &o->quiet, 0, 0},
      {"run.status_every", Kind::kDouble, &o->status_every_s, 0.05, 3600},
      {"run.retry_max", Kind::kInt, &o->retry_max, 0, 1000000},
      {"run.retry_backoff", Kind::kDouble, &o->retry_backoff_s, 0.01, 60},
      {"run.on_source_loss", Kind::kString, &loss_policy, 0, 0},
  };
  std::set<std::string> known_sections;
  for (const Key& k : keys) {
    std::string p = k.path;
    known_sections.insert(p.substr(0, p.find('.')));
  }
  known_sections.insert("udp");

  // Reject unknown sections and keys: a typo must not silently do nothing.
  for (auto&& [sec, node] : root) {
    std::string s(sec.str());
    if (!known_sections.count(s))
      return Status::Error(StatusCode::kInvalidArgument, "%s: unknown section '%s'",
                           path.c_str(), s.c_str());
    if (s == "udp") continue;
    const toml::table* t = node.as_table();
    if (!t)
      return Status::Error(StatusCode::kInvalidArgument, "%s: '%s' must be a table [%s]",
                           path.c_str(), s.c_str(), s.c_str());
    for (auto&& [key, val] : *t) {
      std::string full = s + "." + std::string(key.str());
      const Key* match = nullptr;
      for (const Key& k : keys)
        if (full == k.path) match = &k;
      if (!match)
        return Status::Error(StatusCode::kInvalidArgument, "%s: unknown key '%s'", path.c_str(),
                             full.c_str());
      MYOFACE_RETURN_IF_ERROR(SetKey(path, *match, val));
    }
  }
  if (o->camera.size()) o->camera_given = true;

  if (!loss_policy.empty()) {
    if (loss_policy == "retry") o->on_source_loss = SourceLossPolicy::kRetry;
    else if (loss_policy == "stop") o->on_source_loss = SourceLossPolicy::kStop;
    else
      return Status::Error(StatusCode::kInvalidArgument,
                           "%s: key 'run.on_source_loss' = '%s': must be \"retry\" or \"stop\"",
                           path.c_str(), loss_policy.c_str());
  }

  // [[udp]] destinations: host, port, protocol.
  if (const toml::node* u = root.get("udp")) {
    const toml::array* arr = u->as_array();
    if (!arr)
      return Status::Error(StatusCode::kInvalidArgument,
                           "%s: 'udp' must be an array of tables [[udp]]", path.c_str());
    o->udp.clear();
    int i = 0;
    for (const toml::node& e : *arr) {
      const toml::table* t = e.as_table();
      if (!t)
        return Status::Error(StatusCode::kInvalidArgument, "%s: udp[%d] must be a table",
                             path.c_str(), i);
      UdpTarget target;
      for (auto&& [key, val] : *t) {
        std::string k(key.str());
        if (k == "host" && val.is_string()) target.host = *val.value<std::string>();
        else if (k == "port" && val.is_integer()) {
          int64_t p = *val.value<int64_t>();
          if (p < 1 || p > 65535)
            return Status::Error(StatusCode::kInvalidArgument,
                                 "%s: key 'udp[%d].port' = %lld is out of range [1, 65535]",
                                 path.c_str(), i, static_cast<long long>(p));
          target.port = static_cast<int>(p);
        } else if (k == "protocol" && val.is_string()) target.protocol = *val.value<std::string>();
        else
          return Status::Error(StatusCode::kInvalidArgument,
                               "%s: key 'udp[%d].%s' is unknown or of the wrong type "
                               "(host: string, port: integer, protocol: string)",
                               path.c_str(), i, k.c_str());
      }
      if (target.host.empty() || target.port == 0)
        return Status::Error(StatusCode::kInvalidArgument,
                             "%s: udp[%d] needs both 'host' and 'port'", path.c_str(), i);
      o->udp.push_back(target);
      ++i;
    }
  }
  return Status::Ok();
}

Status ValidateRunOptions(const RunOptions& o) {
  int inputs = (o.camera_given ? 1 : 0) + (o.input.empty() ? 0 : 1) + (o.landmarks.empty() ? 0 : 1);
  if (inputs > 1)
    return Status::Error(StatusCode::kInvalidArgument,
                         "give only one of --camera, --input, --landmarks");
  if (o.camera_given) {
    Status st = platform::CheckCameraName(o.camera);
    if (!st.ok()) return Status::Error(st.code(), "input.camera (--camera): %s", st.message());
  }
  if (platform::IsCameraSpec(o.input) && o.input.size() > 7) {
    Status st = platform::CheckCameraName(o.input.substr(7));
    if (!st.ok()) return Status::Error(st.code(), "input.file (--input): %s", st.message());
  }
  for (const UdpTarget& t : o.udp) {
    if (t.protocol != "myoface" && t.protocol != "vmc" && t.protocol != "openseeface" &&
        t.protocol != "ifacialmocap")
      return Status::Error(StatusCode::kInvalidArgument,
                           "protocol '%s' for %s:%d: must be myoface, vmc, openseeface or ifacialmocap",
                           t.protocol.c_str(), t.host.c_str(), t.port);
  }
  if (o.vmc_names != "vrm0" && o.vmc_names != "vrm1" && o.vmc_names != "arkit")
    return Status::Error(StatusCode::kInvalidArgument,
                         "stream.vmc_names '%s': must be vrm0, vrm1 or arkit", o.vmc_names.c_str());
  if (o.method != "lsq" && o.method != "eq4")
    return Status::Error(StatusCode::kInvalidArgument, "solver.method '%s': must be lsq or eq4",
                         o.method.c_str());
  // The command line gets the ranges of the config keys (the calibration window is
  // allocated at Init: --calibrate-neutral 2000000000 was a std::bad_alloc).
  if (o.calibrate_neutral < 0 || o.calibrate_neutral > kMaxCalibrateNeutralFrames)
    return Status::Error(StatusCode::kInvalidArgument,
                         "calibration.neutral_frames (--calibrate-neutral) = %d: must be 0..%d",
                         o.calibrate_neutral, kMaxCalibrateNeutralFrames);
  if (o.max_width < 16 || o.max_width > 8192 || o.max_height < 16 || o.max_height > 8192)
    return Status::Error(StatusCode::kInvalidArgument,
                         "input.max_width/max_height = %dx%d: must be 16..8192", o.max_width,
                         o.max_height);
  if (o.threads < 1 || o.threads > 4)
    return Status::Error(StatusCode::kInvalidArgument, "threads = %d: must be 1..4", o.threads);
  if (!o.http_listen.empty()) {
    std::string host;
    int port = 0;
    Status st = ParseHostPort(o.http_listen, &host, &port, true);
    if (!st.ok()) return Status::Error(st.code(), "http.listen: %s", st.message());
  } else if (o.http_allow_remote || !o.http_token.empty()) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "--http-allow-remote / --http-token do nothing without --http HOST:PORT");
  }
  if (!(o.http_fps >= 0.5 && o.http_fps <= 60))
    return Status::Error(StatusCode::kInvalidArgument, "http fps = %g: must be 0.5..60", o.http_fps);
  if (o.http_max_clients < 1 || o.http_max_clients > 16)
    return Status::Error(StatusCode::kInvalidArgument, "http clients = %d: must be 1..16",
                         o.http_max_clients);
  if (o.http_calibrate_frames < 1 || o.http_calibrate_frames > 10000)
    return Status::Error(StatusCode::kInvalidArgument,
                         "http calibrate frames = %d: must be 1..10000", o.http_calibrate_frames);
  if (o.preview_every < 1)
    return Status::Error(StatusCode::kInvalidArgument, "preview every = %d: must be >= 1",
                         o.preview_every);
  if (!(o.min_cutoff > 0) || !(o.beta >= 0))
    return Status::Error(StatusCode::kInvalidArgument,
                         "smoothing: min_cutoff must be > 0 and beta >= 0");
  return Status::Ok();
}

}  // namespace myoface::run
