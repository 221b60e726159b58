// `myoface receive`: listens on a UDP port, decodes and validates one of the three
// protocols, prints frames or writes them as CSV, and rejects malformed datagrams with a
// reason (counted, never fatal). The test tool for `myoface run --udp`.
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "command.h"
#include "myoface/platform/sinks/csv_record_writer.h"
#include "myoface/platform/sinks/myoface_decoder.h"
#include "myoface/platform/sinks/openseeface_packet.h"
#include "myoface/platform/sinks/protocol.h"
#include "myoface/platform/sinks/retarget.h"
#include "myoface/platform/sinks/udp_receiver.h"
#include "myoface/platform/sinks/vmc_decoder.h"
#include "myoface/platform/sinks/vmc_encoder.h"

namespace {

using namespace myoface;
using namespace myoface::sinks;

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

struct Options {
  int port = 0;
  std::string protocol = "myoface";
  std::string bind = "127.0.0.1";
  std::string csv;
  long count = 0;
  double timeout_s = 0;
  bool quiet = false;
};

struct Counters {
  unsigned long long datagrams = 0, frames = 0, rejected = 0, truncated = 0, skipped = 0;
};

void PrintCsvFloat(FILE* f, float v) { std::fprintf(f, ",%.7g", static_cast<double>(v)); }

/// A received name made safe to print or to put in a CSV header: control bytes (escape
/// sequences, newlines: a VMC blend name could retitle the terminal, clear the screen or
/// forge log lines) become \xNN, and ',' and '"' become '_' so a header keeps its columns.
/// Bytes >= 0x80 pass (UTF-8 names). The result is cut at `cap` - 1 bytes.
const char* Printable(const char* name, char* out, std::size_t cap) {
  std::size_t n = 0;
  for (const unsigned char* p = reinterpret_cast<const unsigned char*>(name); *p && n + 5 < cap;
       ++p) {
    if (*p < 0x20 || *p == 0x7f) {
      n += static_cast<std::size_t>(std::snprintf(out + n, cap - n, "\\x%02x", *p));
    } else {
      out[n++] = (*p == ',' || *p == '"') ? '_' : static_cast<char>(*p);
    }
  }
  out[n] = '\0';
  return out;
}

/// At most 5 rejection lines a second; the number left out is said with the next one.
class RejectLog {
 public:
  void Print(const char* fmt, ...) __attribute__((format(printf, 2, 3))) {
    const auto now = std::chrono::steady_clock::now();
    if (now - window_ >= std::chrono::seconds(1)) {
      window_ = now;
      lines_ = 0;
    }
    if (++lines_ > 5) {
      ++suppressed_;
      return;
    }
    char line[600];
    va_list ap;
    va_start(ap, fmt);
    std::vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    char safe[600];
    if (suppressed_ > 0) {
      std::fprintf(stderr, "receive: %s (%llu similar lines left out)\n",
                   Printable(line, safe, sizeof safe), suppressed_);
      suppressed_ = 0;
    } else {
      std::fprintf(stderr, "receive: %s\n", Printable(line, safe, sizeof safe));
    }
  }
  /// Says how many lines were left out since the last one printed (at the end).
  void Finish() {
    if (suppressed_ > 0)
      std::fprintf(stderr, "receive: (%llu similar lines left out)\n", suppressed_);
    suppressed_ = 0;
  }

 private:
  std::chrono::steady_clock::time_point window_{};
  int lines_ = 0;
  unsigned long long suppressed_ = 0;
};

/// "out.csv" -> "out-2.csv" for the second set of names (`part` 2), and so on.
std::string PartPath(const std::string& path, int part) {
  if (part <= 1) return path;
  const std::size_t dot = path.find_last_of('.');
  const std::size_t slash = path.find_last_of('/');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  const std::string suffix = "-" + std::to_string(part);
  return has_ext ? path.substr(0, dot) + suffix + path.substr(dot) : path + suffix;
}

/// myoface protocol: rows through the same CsvRecordWriter as `run --record`, so a
/// received CSV equals the sender's record for the frames it got.
class MyofaceSink {
 public:
  Status Handle(const uint8_t* data, std::size_t n, const Options& o, Counters* c, bool* frame) {
    *frame = false;
    MYOFACE_RETURN_IF_ERROR(decoder_.Decode(data, n, &d_));
    if (!d_.has_state) return Status::Ok();
    *frame = true;
    if (!o.csv.empty()) {
      // The columns follow the names: when a complete set of names differs from the one
      // the CSV was opened with (another rig, a restarted sender), that file is closed
      // and the rows go on in the next one (out.csv, out-2.csv, ...), each with its own
      // header. Frames that do not match the current names are counted, not written.
      const bool names_match = decoder_.names_complete() &&
                               decoder_.num_muscle_names() == d_.num_muscles &&
                               decoder_.num_expression_names() == d_.num_expressions;
      if (!names_match) {
        ++c->skipped;  // columns unknown until the names arrive (first frame, then every N)
        return Status::Ok();
      }
      if (csv_open_ && !SameNames()) {
        MYOFACE_RETURN_IF_ERROR(csv_.Close());
        csv_open_ = false;
      }
      if (!csv_open_) {
        names_.clear();
        for (int i = 0; i < decoder_.num_muscle_names(); ++i)
          names_.push_back(Printable(decoder_.muscle_name(i), safe_, sizeof safe_));
        for (int i = 0; i < decoder_.num_expression_names(); ++i)
          names_.push_back(Printable(decoder_.expression_name(i), safe_, sizeof safe_));
        raw_names_.clear();
        for (int i = 0; i < decoder_.num_muscle_names(); ++i)
          raw_names_.push_back(decoder_.muscle_name(i));
        for (int i = 0; i < decoder_.num_expression_names(); ++i)
          raw_names_.push_back(decoder_.expression_name(i));
        const int m = decoder_.num_muscle_names();
        for (int i = 0; i < m; ++i) muscle_ptrs_[i] = names_[static_cast<std::size_t>(i)].c_str();
        for (int i = 0; i < decoder_.num_expression_names(); ++i)
          expr_ptrs_[i] = names_[static_cast<std::size_t>(m + i)].c_str();
        StreamNames names;
        names.num_muscles = m;
        names.muscle_names = muscle_ptrs_;
        names.num_expressions = decoder_.num_expression_names();
        names.expression_names = expr_ptrs_;
        ++part_;
        const std::string path = PartPath(o.csv, part_);
        MYOFACE_RETURN_IF_ERROR(csv_.Open(path.c_str(), names));
        if (part_ > 1)
          std::fprintf(stderr, "receive: the names changed: rows go on in %s\n", path.c_str());
        csv_open_ = true;
      }
      d_.ToFaceState(&state_, decoder_.expression_names(), decoder_.num_expression_names());
      Status st = csv_.Write(state_, d_.has_arkit ? d_.arkit : nullptr);
      if (!st.ok()) ++c->skipped;
      return Status::Ok();
    }
    if (!o.quiet) {
      std::printf(
          "frame %d seq %d t=%.6f %s yaw=%.2f pitch=%.2f roll=%.2f top=%s (%.2f) muscles=%d",
          d_.frame, d_.sequence, d_.time_s, d_.success ? "ok" : "lost",
          static_cast<double>(d_.pose[0]), static_cast<double>(d_.pose[1]),
          static_cast<double>(d_.pose[2]), Printable(d_.top_label, safe_, sizeof safe_),
          static_cast<double>(d_.top_confidence), d_.num_muscles);
      // The three strongest contractions, named when the names are known.
      bool used[kMaxMuscles] = {};
      for (int r = 0; r < 3 && r < d_.num_muscles; ++r) {
        int best = -1;
        for (int i = 0; i < d_.num_muscles; ++i) {
          if (!used[i] && (best < 0 || d_.muscles[i] > d_.muscles[best])) best = i;
        }
        used[best] = true;
        const char* name =
            best < decoder_.num_muscle_names() && decoder_.muscle_name(best)[0] != '\0'
                ? decoder_.muscle_name(best)
                : "?";
        std::printf(" %s=%.3f", Printable(name, safe_, sizeof safe_),
                    static_cast<double>(d_.muscles[best]));
      }
      std::printf("\n");
    }
    return Status::Ok();
  }
  Status Close() { return csv_open_ ? csv_.Close() : Status::Ok(); }

 private:
  bool SameNames() const {
    const int m = decoder_.num_muscle_names(), e = decoder_.num_expression_names();
    if (raw_names_.size() != static_cast<std::size_t>(m + e)) return false;
    for (int i = 0; i < m; ++i)
      if (raw_names_[static_cast<std::size_t>(i)] != decoder_.muscle_name(i)) return false;
    for (int i = 0; i < e; ++i)
      if (raw_names_[static_cast<std::size_t>(m + i)] != decoder_.expression_name(i)) return false;
    return true;
  }
  std::vector<std::string> names_, raw_names_;  // the CSV's columns (printable) and as received
  char safe_[4 * kMaxNameBytes + 8] = {};
  int part_ = 0;
  MyofaceDecoder decoder_;
  MyofaceDatagram d_;
  FaceState state_;
  CsvRecordWriter csv_;
  bool csv_open_ = false;
  const char* muscle_ptrs_[kMaxMuscles] = {};
  const char* expr_ptrs_[kMaxExpressions] = {};
};

Status HandleVmc(const uint8_t* data, std::size_t n, FILE* csv, const Options& o, bool* header,
                 bool* frame) {
  static VmcDatagram d;  // large; one receiver per process
  MYOFACE_RETURN_IF_ERROR(DecodeVmc(data, n, &d));
  *frame = d.num_blend > 0 || d.has_head;
  if (!*frame) return Status::Ok();
  if (csv != nullptr) {
    if (!*header) {
      std::fprintf(csv, "time,loaded,calibration,tracking");
      for (const char* name : kVrm0ShapeNames) std::fprintf(csv, ",%s", name);
      std::fprintf(csv, ",head_x,head_y,head_z,head_qx,head_qy,head_qz,head_qw\n");
      *header = true;
    }
    std::fprintf(csv, "%.7g,%d,%d,%d", static_cast<double>(d.time_s), d.ok[0], d.ok[1], d.ok[3]);
    for (const char* name : kVrm0ShapeNames) {
      float v = d.Blend(name, -1.0f);
      if (v < 0)
        std::fprintf(csv, ",");
      else
        PrintCsvFloat(csv, v);
    }
    for (float v : d.head_position) PrintCsvFloat(csv, v);
    for (float v : d.head_quat_xyzw) PrintCsvFloat(csv, v);
    std::fprintf(csv, "\n");
  } else if (!o.quiet) {
    std::printf("t=%.3f tracking=%d", static_cast<double>(d.time_s), d.ok[3]);
    char safe[4 * kMaxNameBytes + 8];
    for (int i = 0; i < d.num_blend; ++i)
      std::printf(" %s=%.3f", Printable(d.blend_name[i], safe, sizeof safe),
                  static_cast<double>(d.blend_value[i]));
    std::printf(" head=(%.3f %.3f %.3f | %.3f %.3f %.3f %.3f)\n",
                static_cast<double>(d.head_position[0]), static_cast<double>(d.head_position[1]),
                static_cast<double>(d.head_position[2]), static_cast<double>(d.head_quat_xyzw[0]),
                static_cast<double>(d.head_quat_xyzw[1]), static_cast<double>(d.head_quat_xyzw[2]),
                static_cast<double>(d.head_quat_xyzw[3]));
  }
  return Status::Ok();
}

Status HandleOsf(const uint8_t* data, std::size_t n, FILE* csv, const Options& o, bool* header,
                 bool* frame) {
  static OpenSeeFaceFace faces[kOpenSeeFaceMaxFaces];
  int num = 0;
  MYOFACE_RETURN_IF_ERROR(DecodeOpenSeeFace(data, n, faces, kOpenSeeFaceMaxFaces, &num));
  *frame = num > 0;
  for (int i = 0; i < num; ++i) {
    const OpenSeeFaceFace& f = faces[i];
    if (csv != nullptr) {
      if (!*header) {
        std::fprintf(
            csv,
            "time,id,success,width,height,right_eye_open,left_eye_open,pnp_error,qx,qy,qz,qw,"
            "pitch,yaw,roll,tx,ty,tz");
        for (const char* name : kOpenSeeFaceFeatureNames) std::fprintf(csv, ",%s", name);
        std::fprintf(csv, "\n");
        *header = true;
      }
      std::fprintf(csv, "%.6f,%d,%u", f.time, f.id, static_cast<unsigned>(f.success));
      const float vals[] = {f.width, f.height, f.right_eye_open, f.left_eye_open, f.pnp_error};
      for (float v : vals) PrintCsvFloat(csv, v);
      for (float v : f.quaternion_xyzw) PrintCsvFloat(csv, v);
      for (float v : f.euler_deg) PrintCsvFloat(csv, v);
      for (float v : f.translation) PrintCsvFloat(csv, v);
      for (float v : f.features) PrintCsvFloat(csv, v);
      std::fprintf(csv, "\n");
    } else if (!o.quiet) {
      std::printf(
          "t=%.3f id=%d success=%u euler=(%.2f %.2f %.2f) eyes=(%.2f %.2f) mouth_open=%.2f "
          "mouth_wide=%.2f\n",
          f.time, f.id, static_cast<unsigned>(f.success), static_cast<double>(f.euler_deg[0]),
          static_cast<double>(f.euler_deg[1]), static_cast<double>(f.euler_deg[2]),
          static_cast<double>(f.left_eye_open), static_cast<double>(f.right_eye_open),
          static_cast<double>(f.features[kOsfMouthOpen]),
          static_cast<double>(f.features[kOsfMouthWide]));
    }
  }
  return Status::Ok();
}

int Run(const Options& o) {
  Protocol protocol;
  if (!ParseProtocol(o.protocol.c_str(), &protocol)) {
    std::fprintf(stderr, "receive: unknown protocol \"%s\" (myoface, vmc or openseeface)\n",
                 o.protocol.c_str());
    return cli::kExitUsage;
  }
  if (o.port < 0 || o.port > 65535) {
    std::fprintf(stderr, "receive: --port %d outside 0..65535\n", o.port);
    return cli::kExitUsage;
  }
  UdpReceiver rx;
  Status st = rx.Bind(o.bind.c_str(), static_cast<uint16_t>(o.port));
  if (!st.ok()) {
    std::fprintf(stderr, "receive: %s\n", st.message());
    return cli::kExitError;
  }
  FILE* csv = nullptr;
  if (!o.csv.empty() && protocol != Protocol::kMyoface) {
    csv = std::fopen(o.csv.c_str(), "w");
    if (csv == nullptr) {
      std::fprintf(stderr, "receive: cannot create \"%s\": %s\n", o.csv.c_str(),
                   std::strerror(errno));
      return cli::kExitError;
    }
  }
  std::fprintf(stderr, "receive: listening on %s port %u for %s\n", o.bind.c_str(),
               static_cast<unsigned>(rx.port()), ProtocolName(protocol));
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);

  auto myoface_sink = std::make_unique<MyofaceSink>();
  RejectLog rejects;
  static uint8_t buf[65536];
  Counters c;
  bool header = false;
  const int timeout_ms = o.timeout_s > 0 ? static_cast<int>(o.timeout_s * 1000.0) : -1;
  int rc = cli::kExitOk;
  while (!g_stop && (o.count <= 0 || c.frames < static_cast<unsigned long long>(o.count))) {
    std::size_t n = 0;
    ReceiveResult r = rx.Receive(buf, sizeof buf, &n, timeout_ms);
    if (r == ReceiveResult::kTimeout) {
      std::fprintf(stderr, "receive: no datagram for %g s, stopping\n", o.timeout_s);
      if (c.frames == 0) rc = cli::kExitError;
      break;
    }
    if (r == ReceiveResult::kInterrupted) continue;
    if (r == ReceiveResult::kError) {
      std::fprintf(stderr, "receive: socket error: %s\n", std::strerror(rx.last_errno()));
      rc = cli::kExitError;
      break;
    }
    ++c.datagrams;
    if (r == ReceiveResult::kTruncated) {
      ++c.truncated;
      ++c.rejected;
      rejects.Print("rejected datagram %llu: %zu bytes, larger than the %zu-byte buffer",
                    c.datagrams, n, sizeof buf);
      continue;
    }
    bool frame = false;
    switch (protocol) {
      case Protocol::kMyoface:
        st = myoface_sink->Handle(buf, n, o, &c, &frame);
        break;
      case Protocol::kVmc:
        st = HandleVmc(buf, n, csv, o, &header, &frame);
        break;
      case Protocol::kOpenSeeFace:
        st = HandleOsf(buf, n, csv, o, &header, &frame);
        break;
      case Protocol::kIFacialMocap:
        // Text: shown as received (the reference readers are the receivers' own).
        frame = true;
        if (!o.quiet)
          std::printf("%.*s\n", static_cast<int>(n), reinterpret_cast<const char*>(buf));
        break;
    }
    if (!st.ok()) {
      ++c.rejected;
      rejects.Print("rejected datagram %llu (%zu bytes): %s", c.datagrams, n, st.message());
      continue;
    }
    if (frame) ++c.frames;
    std::fflush(stdout);
  }
  rejects.Finish();
  st = myoface_sink->Close();
  if (!st.ok()) {
    std::fprintf(stderr, "receive: %s\n", st.message());
    rc = cli::kExitError;
  }
  if (csv != nullptr && std::fclose(csv) != 0) {
    std::fprintf(stderr, "receive: writing \"%s\" failed: %s\n", o.csv.c_str(),
                 std::strerror(errno));
    rc = cli::kExitError;
  }
  std::fprintf(
      stderr,
      "receive: %llu datagrams, %llu frames, %llu rejected, %llu not written (names unknown)\n",
      c.datagrams, c.frames, c.rejected, c.skipped);
  if (g_stop) return cli::kExitInterrupted;
  return rc;
}

void Setup(CLI::App& app, int* exit_code) {
  auto opts = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "receive", "Receive, decode and validate a myoface/vmc/openseeface UDP stream");
  cmd->add_option("--port,-p", opts->port, "UDP port to listen on")->required();
  cmd->add_option("--protocol", opts->protocol, "myoface | vmc | openseeface | ifacialmocap")
      ->capture_default_str();
  cmd->add_option("--bind", opts->bind, "Local address to bind (numeric IPv4/IPv6)")
      ->capture_default_str();
  cmd->add_option("--csv", opts->csv,
                  "Write the decoded frames as CSV here instead of printing them");
  cmd->add_option("--count,-n", opts->count, "Stop after this many frames (0: no limit)");
  cmd->add_option("--timeout", opts->timeout_s,
                  "Stop after this many seconds without a datagram (0: wait forever)");
  cmd->add_flag("--quiet,-q", opts->quiet, "Print only the summary");
  cmd->callback([opts, exit_code] { *exit_code = Run(*opts); });
}

}  // namespace

MYOFACE_COMMAND("receive", Setup);
