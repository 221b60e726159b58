// TOML config for `myoface run` (toml++). The file mirrors the command line: every
// option has a key, and the command line overrides the file. Driven by the option schema
// (run_option_schema.h), so every key has exactly one type and one range, the command
// line's, and every error names the key.
#include <cmath>
#include <cstdio>
#include <set>
#include <string>

#include <toml++/toml.h>

#include "myoface/platform/input/frame_source_factory.h"
#include "myoface/runtime/whole_file.h"
#include "run_option_schema.h"
#include "run_options.h"
#include "toml_key_depth.h"

namespace myoface::run {
namespace {

std::string NodeTypeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "string";
    case toml::node_type::integer:
      return "integer";
    case toml::node_type::floating_point:
      return "float";
    case toml::node_type::boolean:
      return "boolean";
    case toml::node_type::table:
      return "table";
    case toml::node_type::array:
      return "array";
    default:
      return "other";
  }
}

// One key of the file, typed and range-checked by its row of the option schema.
Status SetKey(const std::string& file, const OptionSpec& k, const toml::node& n, RunOptions* o) {
  auto wrong = [&](const char* want) {
    return Status::Error(StatusCode::kInvalidArgument, "%s: key '%s' must be %s, got %s",
                         file.c_str(), k.key, want, NodeTypeName(n).c_str());
  };
  auto range = [&](double v) {
    if (!(v >= k.lo && v <= k.hi))
      return Status::Error(StatusCode::kInvalidArgument,
                           "%s: key '%s' = %g is out of range [%g, %g]", file.c_str(), k.key, v,
                           k.lo, k.hi);
    return Status::Ok();
  };
  switch (k.kind) {
    case OptionKind::kString:
      if (!n.is_string()) return wrong("a string");
      *static_cast<std::string*>(k.field(*o)) = *n.value<std::string>();
      return Status::Ok();
    case OptionKind::kFlag:
    case OptionKind::kOnOff:
      if (!n.is_boolean()) return wrong("a boolean");
      *static_cast<bool*>(k.field(*o)) = *n.value<bool>();
      return Status::Ok();
    case OptionKind::kInt:
    case OptionKind::kLong: {
      if (!n.is_integer()) return wrong("an integer");
      const int64_t v = *n.value<int64_t>();
      MYOFACE_RETURN_IF_ERROR(range(static_cast<double>(v)));
      if (k.kind == OptionKind::kInt)
        *static_cast<int*>(k.field(*o)) = static_cast<int>(v);
      else
        *static_cast<long*>(k.field(*o)) = static_cast<long>(v);
      return Status::Ok();
    }
    case OptionKind::kFloat:
    case OptionKind::kDouble: {
      if (!n.is_number()) return wrong("a number");
      const double v = *n.value<double>();
      MYOFACE_RETURN_IF_ERROR(range(v));
      if (k.kind == OptionKind::kFloat)
        *static_cast<float*>(k.field(*o)) = static_cast<float>(v);
      else
        *static_cast<double*>(k.field(*o)) = v;
      return Status::Ok();
    }
    case OptionKind::kChoice: {
      if (!n.is_string()) return wrong("a string");
      const std::string v = *n.value<std::string>();
      std::string names;
      for (int i = 0; k.choices[i] != nullptr; ++i) {
        if (v == k.choices[i]) {
          k.set_choice(*o, i);
          return Status::Ok();
        }
        names += std::string(i ? ", " : "") + "\"" + k.choices[i] + "\"";
      }
      return Status::Error(StatusCode::kInvalidArgument, "%s: key '%s' = '%s': must be one of %s",
                           file.c_str(), k.key, v.c_str(), names.c_str());
    }
  }
  return Status::Error(StatusCode::kInternal, "unhandled option kind");
}

}  // namespace

Status ParseHostPort(const std::string& text, std::string* host, int* port, bool allow_any_port) {
  std::string h, p;
  if (!text.empty() && text[0] == '[') {
    auto close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':')
      return Status::Error(StatusCode::kInvalidArgument, "'%s': expected [IPv6]:PORT",
                           text.c_str());
    h = text.substr(1, close - 1);
    p = text.substr(close + 2);
  } else {
    auto colon = text.rfind(':');
    if (colon == std::string::npos || colon == 0)
      return Status::Error(StatusCode::kInvalidArgument, "'%s': expected HOST:PORT", text.c_str());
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
  std::size_t num_keys = 0;
  const OptionSpec* keys = RunOptionSchema(&num_keys);
  std::set<std::string> known_sections;
  for (std::size_t i = 0; i < num_keys; ++i) {
    if (keys[i].key == nullptr) continue;
    const std::string p = keys[i].key;
    known_sections.insert(p.substr(0, p.find('.')));
  }
  known_sections.insert("udp");

  // Reject unknown sections and keys: a typo must not silently do nothing.
  for (auto&& [sec, node] : root) {
    std::string s(sec.str());
    if (!known_sections.count(s))
      return Status::Error(StatusCode::kInvalidArgument, "%s: unknown section '%s'", path.c_str(),
                           s.c_str());
    if (s == "udp") continue;
    const toml::table* t = node.as_table();
    if (!t)
      return Status::Error(StatusCode::kInvalidArgument, "%s: '%s' must be a table [%s]",
                           path.c_str(), s.c_str(), s.c_str());
    for (auto&& [key, val] : *t) {
      std::string full = s + "." + std::string(key.str());
      const OptionSpec* match = FindOptionSpec(full.c_str());
      if (!match)
        return Status::Error(StatusCode::kInvalidArgument, "%s: unknown key '%s'", path.c_str(),
                             full.c_str());
      MYOFACE_RETURN_IF_ERROR(SetKey(path, *match, val, o));
    }
  }
  if (o->camera.size()) o->camera_given = true;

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
        if (k == "host" && val.is_string())
          target.host = *val.value<std::string>();
        else if (k == "port" && val.is_integer()) {
          int64_t p = *val.value<int64_t>();
          if (p < 1 || p > 65535)
            return Status::Error(StatusCode::kInvalidArgument,
                                 "%s: key 'udp[%d].port' = %lld is out of range [1, 65535]",
                                 path.c_str(), i, static_cast<long long>(p));
          target.port = static_cast<int>(p);
        } else if (k == "protocol" && val.is_string()) {
          const std::string name = *val.value<std::string>();
          if (!sinks::ParseProtocol(name.c_str(), &target.protocol))
            return Status::Error(StatusCode::kInvalidArgument,
                                 "%s: key 'udp[%d].protocol' = '%s': must be myoface, vmc, "
                                 "openseeface or ifacialmocap",
                                 path.c_str(), i, name.c_str());
        } else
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
  // Every option's own range (the command line's values too: CLI11 checks them as well,
  // but RunOptions filled by a program, a test or a future front end comes through here).
  std::size_t num_specs = 0;
  const OptionSpec* specs = RunOptionSchema(&num_specs);
  for (std::size_t i = 0; i < num_specs; ++i)
    MYOFACE_RETURN_IF_ERROR(CheckOptionRange(specs[i], o));
  if (!o.http_listen.empty()) {
    std::string host;
    int port = 0;
    Status st = ParseHostPort(o.http_listen, &host, &port, true);
    if (!st.ok()) return Status::Error(st.code(), "http.listen: %s", st.message());
  }
  // Options that only qualify another (--http-token without --http, ...) are the front
  // end's to judge: only it knows whether the command line or a file gave them
  // (run_option_needs.h).
  return Status::Ok();
}

}  // namespace myoface::run
