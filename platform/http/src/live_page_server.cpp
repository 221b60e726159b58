#include "myoface/platform/http/live_page_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <libwebsockets.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <thread>
#include <vector>

#include "jpeg_gray_encoder.h"
#include "web_assets.h"

namespace myoface::http {
namespace {

constexpr const char* kProtocolName = "myoface-live";
constexpr std::size_t kMaxCommandBytes = 64;    // longest control message accepted
constexpr std::size_t kStateJsonBytes = 16384;  // one frame's numbers as JSON, at most
constexpr int kJpegQuality = 70;
// Images wider than this go to the page at half size (a phone does not need 1080p).
constexpr int kHalveAbovePx = 960;

const char* NeutralName(NeutralSource n) {
  switch (n) {
    case NeutralSource::kAutomatic:
      return "automatic";
    case NeutralSource::kCalibrated:
      return "calibrated";
    case NeutralSource::kModel:
      break;
  }
  return "model";
}

bool IsLoopback(const std::string& host) {
  if (host == "localhost") return true;
  in_addr a4{};
  if (inet_pton(AF_INET, host.c_str(), &a4) == 1) return (ntohl(a4.s_addr) >> 24) == 127;
  in6_addr a6{};
  if (inet_pton(AF_INET6, host.c_str(), &a6) == 1) return IN6_IS_ADDR_LOOPBACK(&a6);
  return false;
}

bool RandomToken(std::string* out) {
  unsigned char bytes[16];
  int fd = open("/dev/urandom", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  ssize_t n = read(fd, bytes, sizeof(bytes));
  close(fd);
  if (n != static_cast<ssize_t>(sizeof(bytes))) return false;
  static const char kHex[] = "0123456789abcdef";
  out->clear();
  for (unsigned char b : bytes) {
    out->push_back(kHex[b >> 4]);
    out->push_back(kHex[b & 15]);
  }
  return true;
}

// Constant-time comparison: the token must not leak through response timing.
bool SameToken(const char* given, const std::string& token) {
  const std::size_t n = std::strlen(given);
  unsigned diff = static_cast<unsigned>(n ^ token.size());
  for (std::size_t i = 0; i < token.size(); ++i) {
    diff |= static_cast<unsigned char>(token[i]) ^ static_cast<unsigned char>(i < n ? given[i] : 0);
  }
  return diff == 0;
}

void Put32(uint8_t* p, uint32_t v) { std::memcpy(p, &v, 4); }  // little-endian targets

}  // namespace

// Everything the service thread owns, plus the one slot the frame thread writes.
struct LivePageServer::Impl {
  LivePageOptions opts;
  LivePageRig rig;
  std::atomic<uint32_t>* requests = nullptr;  // the owner's TakeRequests() bits
  lws_context* context = nullptr;
  std::thread thread;
  std::atomic<bool> stop{false};
  int bound_port = 0;

  // --- the slot: written by Publish() under try_lock, read by the service thread ---
  std::mutex slot_mutex;
  uint64_t slot_seq = 0;  // bumped per published frame
  LiveSnapshot slot_snap;
  std::vector<uint8_t> slot_image;  // max_width * max_height
  int slot_w = 0, slot_h = 0;
  std::vector<float> slot_xyz;  // num_vertices * 3
  bool slot_has_xyz = false;
  std::chrono::steady_clock::time_point last_publish{};

  // --- service thread only ---
  uint64_t taken_seq = 0;
  LiveSnapshot snap;
  std::vector<uint8_t> image;
  std::vector<uint8_t> half;  // the halved image for large frames
  int img_w = 0, img_h = 0;
  JpegGrayEncoder jpeg;
  std::size_t jpeg_size = 0;       // 0 = no image this generation
  std::vector<uint8_t> state_msg;  // LWS_PRE + JSON
  std::size_t state_size = 0;
  std::vector<uint8_t> xyz_msg;  // LWS_PRE + 'V' + frame + xyz
  bool has_xyz = false;
  std::vector<uint8_t> mesh_msg;  // LWS_PRE + 'M' + counts + xyz + indices
  std::vector<uint8_t> ack_msg;   // LWS_PRE + {"type":"ack",...}
  uint64_t generation = 0;        // bumped when the service thread takes a new slot
  int clients = 0;
  std::atomic<uint64_t> sent{0};
  std::atomic<uint64_t> refused{0};

  void TakeSlot();
  void BuildStateJson();
  void BuildMesh();
};

namespace {

// Per WebSocket connection.
struct Session {
  bool counted = false;  // ESTABLISHED ran (lws also reports CLOSED for refused upgrades)
  bool mesh_sent = false;
  uint64_t state_gen = 0, jpeg_gen = 0, xyz_gen = 0;  // last generation sent of each
  int ack_pending = 0;                                // 0 none, else the command's result to report
  char ack_cmd[16] = {0};
};

// Per HTTP request.
struct HttpTransfer {
  const uint8_t* body = nullptr;
  std::size_t size = 0, sent = 0;
};

LivePageServer::Impl* ImplOf(lws* wsi) {
  return static_cast<LivePageServer::Impl*>(lws_context_user(lws_get_context(wsi)));
}

int WriteMessage(LivePageServer::Impl* impl, lws* wsi, uint8_t* payload, std::size_t size,
                 lws_write_protocol kind) {
  const int n = lws_write(wsi, payload, size, kind);
  if (n < static_cast<int>(size)) return -1;
  impl->sent.fetch_add(1, std::memory_order_relaxed);
  return 0;
}

int HttpCallback(lws* wsi, lws_callback_reasons reason, void* user, void* in, std::size_t len) {
  LivePageServer::Impl* impl = ImplOf(wsi);
  auto* xfer = static_cast<HttpTransfer*>(user);
  switch (reason) {
    case LWS_CALLBACK_HTTP: {
      // Only GET; only the page and its script; the page only with the token.
      if (lws_hdr_total_length(wsi, WSI_TOKEN_GET_URI) <= 0) {
        lws_return_http_status(wsi, HTTP_STATUS_METHOD_NOT_ALLOWED, nullptr);
        return -1;
      }
      const char* uri = static_cast<const char*>(in);
      Asset asset{};
      const char* type = nullptr;
      if (std::strcmp(uri, "/") == 0 || std::strcmp(uri, "/index.html") == 0) {
        char arg[96];
        const char* token = lws_get_urlarg_by_name(wsi, "token=", arg, sizeof(arg));
        if (!token || !SameToken(token, impl->opts.token)) {
          lws_return_http_status(wsi, HTTP_STATUS_FORBIDDEN,
                                 "myoface: add ?token= as printed by myoface run");
          return -1;
        }
        asset = IndexHtml();
        type = "text/html; charset=utf-8";
      } else if (std::strcmp(uri, "/app.js") == 0) {
        asset = AppJs();  // static code, no data: served without the token
        type = "text/javascript; charset=utf-8";
      } else {
        lws_return_http_status(wsi, HTTP_STATUS_NOT_FOUND, nullptr);
        return -1;
      }
      uint8_t buf[LWS_PRE + 1024];
      uint8_t* start = buf + LWS_PRE;
      uint8_t* p = start;
      uint8_t* end = buf + sizeof(buf) - 1;
      if (lws_add_http_common_headers(wsi, HTTP_STATUS_OK, type, asset.size, &p, end)) return 1;
      static const char kCsp[] =
          "default-src 'self'; style-src 'self' 'unsafe-inline'; img-src 'self' blob: data:; "
          "connect-src 'self' ws: wss:";
      if (lws_add_http_header_by_name(
              wsi, reinterpret_cast<const unsigned char*>("content-security-policy:"),
              reinterpret_cast<const unsigned char*>(kCsp), static_cast<int>(sizeof(kCsp) - 1), &p,
              end) ||
          lws_add_http_header_by_name(wsi, reinterpret_cast<const unsigned char*>("cache-control:"),
                                      reinterpret_cast<const unsigned char*>("no-store"), 8, &p,
                                      end) ||
          lws_add_http_header_by_name(
              wsi, reinterpret_cast<const unsigned char*>("x-content-type-options:"),
              reinterpret_cast<const unsigned char*>("nosniff"), 7, &p, end)) {
        return 1;
      }
      if (lws_finalize_write_http_header(wsi, start, &p, end)) return 1;
      xfer->body = asset.data;
      xfer->size = asset.size;
      xfer->sent = 0;
      lws_callback_on_writable(wsi);
      return 0;
    }
    case LWS_CALLBACK_HTTP_WRITEABLE: {
      if (!xfer->body) break;
      // lws_write needs LWS_PRE writable bytes before the data: send through a chunk buffer.
      uint8_t chunk[LWS_PRE + 16384];
      const std::size_t n = std::min<std::size_t>(xfer->size - xfer->sent, 16384);
      std::memcpy(chunk + LWS_PRE, xfer->body + xfer->sent, n);
      xfer->sent += n;
      const bool last = xfer->sent >= xfer->size;
      if (lws_write(wsi, chunk + LWS_PRE, n, last ? LWS_WRITE_HTTP_FINAL : LWS_WRITE_HTTP) !=
          static_cast<int>(n)) {
        return 1;
      }
      if (!last) {
        lws_callback_on_writable(wsi);
        return 0;
      }
      xfer->body = nullptr;
      if (lws_http_transaction_completed(wsi)) return -1;
      return 0;
    }
    case LWS_CALLBACK_EVENT_WAIT_CANCELLED:
      // Publish() rang: take the new frame, then wake every client that wants it.
      if (impl && !impl->stop.load(std::memory_order_acquire)) {
        impl->TakeSlot();
        lws_callback_on_writable_all_protocol(lws_get_context(wsi), &lws_get_protocol(wsi)[1]);
      }
      return 0;
    default:
      break;
  }
  return lws_callback_http_dummy(wsi, reason, user, in, len);
}

int LiveCallback(lws* wsi, lws_callback_reasons reason, void* user, void* in, std::size_t len) {
  LivePageServer::Impl* impl = ImplOf(wsi);
  auto* s = static_cast<Session*>(user);
  switch (reason) {
    case LWS_CALLBACK_FILTER_PROTOCOL_CONNECTION: {
      // Non-zero refuses the upgrade: wrong path, wrong token, a foreign page, or full.
      char uri[64];
      if (lws_hdr_copy(wsi, uri, sizeof(uri), WSI_TOKEN_GET_URI) <= 0 ||
          std::strcmp(uri, "/ws") != 0) {
        impl->refused.fetch_add(1);
        return 1;
      }
      char arg[96];
      const char* token = lws_get_urlarg_by_name(wsi, "token=", arg, sizeof(arg));
      if (!token || !SameToken(token, impl->opts.token)) {
        impl->refused.fetch_add(1);
        return 1;
      }
      // A browser says where the page that opens the socket came from: only ours may.
      char origin[256], host[200];
      const int no = lws_hdr_copy(wsi, origin, sizeof(origin), WSI_TOKEN_ORIGIN);
      if (no > 0) {
        char expect[256];
        if (lws_hdr_copy(wsi, host, sizeof(host), WSI_TOKEN_HOST) <= 0) {
          impl->refused.fetch_add(1);
          return 1;
        }
        std::snprintf(expect, sizeof(expect), "http://%s", host);
        if (std::strcmp(origin, expect) != 0) {
          impl->refused.fetch_add(1);
          return 1;
        }
      }
      if (impl->clients >= impl->opts.max_clients) {
        impl->refused.fetch_add(1);
        return 1;
      }
      return 0;
    }
    case LWS_CALLBACK_ESTABLISHED:
      *s = Session{};
      s->counted = true;
      ++impl->clients;
      lws_callback_on_writable(wsi);
      return 0;
    case LWS_CALLBACK_CLOSED:
      if (s && s->counted) --impl->clients;
      if (s) s->counted = false;
      return 0;
    case LWS_CALLBACK_RECEIVE: {
      // Controls are short text messages; anything else closes the connection.
      if (!lws_is_first_fragment(wsi) || !lws_is_final_fragment(wsi) || lws_frame_is_binary(wsi) ||
          len > kMaxCommandBytes) {
        lws_close_reason(wsi, LWS_CLOSE_STATUS_POLICY_VIOLATION, nullptr, 0);
        return -1;
      }
      const char* msg = static_cast<const char*>(in);
      auto is = [&](const char* text) {
        return len == std::strlen(text) && std::memcmp(msg, text, len) == 0;
      };
      if (is("{\"cmd\":\"calibrate\"}")) {
        impl->requests->fetch_or(kRequestCalibrate, std::memory_order_acq_rel);
        std::snprintf(s->ack_cmd, sizeof(s->ack_cmd), "calibrate");
      } else if (is("{\"cmd\":\"reset\"}")) {
        impl->requests->fetch_or(kRequestReset, std::memory_order_acq_rel);
        std::snprintf(s->ack_cmd, sizeof(s->ack_cmd), "reset");
      } else {
        lws_close_reason(wsi, LWS_CLOSE_STATUS_POLICY_VIOLATION, nullptr, 0);
        return -1;
      }
      s->ack_pending = 1;
      lws_callback_on_writable(wsi);
      return 0;
    }
    case LWS_CALLBACK_SERVER_WRITEABLE: {
      // One message per writeable callback (libwebsockets' rule), newest data only.
      if (lws_send_pipe_choked(wsi)) {
        lws_callback_on_writable(wsi);
        return 0;
      }
      int rc = 0;
      if (!s->mesh_sent && !impl->mesh_msg.empty()) {
        rc = WriteMessage(impl, wsi, impl->mesh_msg.data() + LWS_PRE,
                          impl->mesh_msg.size() - LWS_PRE, LWS_WRITE_BINARY);
        s->mesh_sent = true;
      } else if (s->ack_pending) {
        const int n =
            std::snprintf(reinterpret_cast<char*>(impl->ack_msg.data() + LWS_PRE), 96,
                          "{\"type\":\"ack\",\"cmd\":\"%s\",\"result\":\"started\"}", s->ack_cmd);
        rc = WriteMessage(impl, wsi, impl->ack_msg.data() + LWS_PRE, static_cast<std::size_t>(n),
                          LWS_WRITE_TEXT);
        s->ack_pending = 0;
      } else if (s->state_gen < impl->generation && impl->state_size > 0) {
        rc = WriteMessage(impl, wsi, impl->state_msg.data() + LWS_PRE, impl->state_size,
                          LWS_WRITE_TEXT);
        s->state_gen = impl->generation;
      } else if (s->jpeg_gen < impl->generation && impl->jpeg_size > 0) {
        uint8_t* msg = impl->jpeg.out() + JpegGrayEncoder::offset() - 5;
        rc = WriteMessage(impl, wsi, msg, impl->jpeg_size + 5, LWS_WRITE_BINARY);
        s->jpeg_gen = impl->generation;
      } else if (s->xyz_gen < impl->generation && impl->has_xyz) {
        rc = WriteMessage(impl, wsi, impl->xyz_msg.data() + LWS_PRE, impl->xyz_msg.size() - LWS_PRE,
                          LWS_WRITE_BINARY);
        s->xyz_gen = impl->generation;
      } else {
        return 0;  // up to date
      }
      if (rc) return -1;
      lws_callback_on_writable(wsi);  // more may be pending
      return 0;
    }
    default:
      break;
  }
  return 0;
}

const lws_protocols kProtocols[] = {
    {"http", HttpCallback, sizeof(HttpTransfer), 0, 0, nullptr, 0},
    {kProtocolName, LiveCallback, sizeof(Session), kMaxCommandBytes, 0, nullptr, 0},
    {nullptr, nullptr, 0, 0, 0, nullptr, 0},
};

}  // namespace

void LivePageServer::Impl::BuildMesh() {
  const std::size_t nv = static_cast<std::size_t>(rig.num_vertices);
  const std::size_t nt = static_cast<std::size_t>(rig.num_triangles);
  mesh_msg.assign(LWS_PRE + 9 + nv * 12 + nt * 12, 0);
  uint8_t* p = mesh_msg.data() + LWS_PRE;
  p[0] = 'M';
  Put32(p + 1, static_cast<uint32_t>(nv));
  Put32(p + 5, static_cast<uint32_t>(nt));
  if (nv) std::memcpy(p + 9, rig.neutral_xyz, nv * 12);
  if (nt) std::memcpy(p + 9 + nv * 12, rig.triangles, nt * 12);
}

void LivePageServer::Impl::TakeSlot() {
  {
    std::lock_guard<std::mutex> lock(slot_mutex);
    if (slot_seq == taken_seq) return;
    taken_seq = slot_seq;
    snap = slot_snap;
    img_w = slot_w;
    img_h = slot_h;
    if (img_w > 0)
      std::memcpy(image.data(), slot_image.data(), static_cast<std::size_t>(img_w) * img_h);
    has_xyz = slot_has_xyz;
    if (has_xyz) {
      std::memcpy(xyz_msg.data() + LWS_PRE + 5, slot_xyz.data(), slot_xyz.size() * sizeof(float));
    }
  }
  // Outside the lock: the frame thread can publish the next frame meanwhile.
  jpeg_size = 0;
  if (img_w > 0) {
    const uint8_t* px = image.data();
    int w = img_w, h = img_h;
    if (img_w > kHalveAbovePx) {  // 2x2 box filter
      w = img_w / 2;
      h = img_h / 2;
      for (int y = 0; y < h; ++y) {
        const uint8_t* r0 = image.data() + static_cast<std::size_t>(2 * y) * img_w;
        const uint8_t* r1 = r0 + img_w;
        uint8_t* o = half.data() + static_cast<std::size_t>(y) * w;
        for (int x = 0; x < w; ++x)
          o[x] =
              static_cast<uint8_t>((r0[2 * x] + r0[2 * x + 1] + r1[2 * x] + r1[2 * x + 1] + 2) / 4);
      }
      px = half.data();
    }
    jpeg_size = jpeg.Encode(px, w, h, w);
    if (jpeg_size) {
      uint8_t* hdr = jpeg.out() + JpegGrayEncoder::offset() - 5;
      hdr[0] = 'J';
      Put32(hdr + 1, static_cast<uint32_t>(snap.frame));
    }
  }
  if (has_xyz) {
    uint8_t* p = xyz_msg.data() + LWS_PRE;
    p[0] = 'V';
    Put32(p + 1, static_cast<uint32_t>(snap.frame));
  }
  BuildStateJson();  // landmarks scaled like the image
  ++generation;
}

void LivePageServer::Impl::BuildStateJson() {
  char* out = reinterpret_cast<char*>(state_msg.data() + LWS_PRE);
  const std::size_t cap = kStateJsonBytes;
  std::size_t n = 0;
  bool full = false;
  auto put = [&](const char* fmt, auto... args) {
    if (full) return;
    const int k = std::snprintf(out + n, cap - n, fmt, args...);
    if (k < 0 || static_cast<std::size_t>(k) >= cap - n) {
      full = true;
      return;
    }
    n += static_cast<std::size_t>(k);
  };
  // Non-finite numbers have no JSON spelling: they go out as 0 (never NaN on the wire).
  auto num = [](float v) { return std::isfinite(v) ? static_cast<double>(v) : 0.0; };
  const char* top = "neutral";
  if (snap.top_expression >= 0 && snap.top_expression < rig.num_expressions) {
    top = rig.expression_names[snap.top_expression];
  }
  const float scale = img_w > kHalveAbovePx ? 0.5f : 1.0f;
  put("{\"type\":\"state\",\"frame\":%llu,\"fps\":%.2f,\"latency_ms\":%.2f,",
      static_cast<unsigned long long>(snap.frame), num(snap.fps), num(snap.latency_ms));
  put("\"face\":%s,\"tracked\":%s,\"valid\":%s,\"top\":\"%s\",\"top_conf\":%.3f,",
      snap.face ? "true" : "false", snap.tracked ? "true" : "false", snap.valid ? "true" : "false",
      top, num(snap.top_confidence));
  put("\"neutral\":\"%s\",\"neutral_conf\":%.3f,\"calibrating\":%d,", NeutralName(snap.neutral),
      num(snap.neutral_confidence), snap.calibrating);
  put("\"pose\":[%.2f,%.2f,%.2f],\"img_scale\":%.2f,\"lm\":[", num(snap.yaw_deg),
      num(snap.pitch_deg), num(snap.roll_deg), static_cast<double>(scale));
  for (int k = 0; k < snap.num_landmarks; ++k) {
    put(k ? ",%.1f,%.1f" : "%.1f,%.1f", num(snap.landmarks_px[2 * k] * scale),
        num(snap.landmarks_px[2 * k + 1] * scale));
  }
  put("],\"pupils\":[");
  bool first = true;
  for (int e = 0; e < 2; ++e) {
    if (!snap.pupil_found[e]) continue;
    put(first ? "[%.1f,%.1f]" : ",[%.1f,%.1f]", num(snap.pupil_px[e][0] * scale),
        num(snap.pupil_px[e][1] * scale));
    first = false;
  }
  // The five strongest muscles, by their share of the range.
  int order[kMaxMuscles];
  const int m = rig.num_muscles;
  for (int i = 0; i < m; ++i) order[i] = i;
  auto share = [&](int i) {
    const float hi = rig.muscle_hi[i] != 0 ? std::fabs(rig.muscle_hi[i]) : 1.0f;
    const float v = std::fabs(snap.contraction[i]) / hi;
    return std::isfinite(v) ? v : 0.0f;
  };
  const int shown = std::min(m, 5);
  std::partial_sort(order, order + shown, order + m,
                    [&](int a, int b) { return share(a) > share(b); });
  put("],\"muscles\":[");
  for (int j = 0; j < shown; ++j) {
    const int i = order[j];
    put(j ? ",[\"%s\",%.3f,%.3f]" : "[\"%s\",%.3f,%.3f]", rig.muscle_names[i],
        num(snap.contraction[i]), num(rig.muscle_hi[i]));
  }
  put("]}");
  state_size =
      full ? 0
           : n;  // a frame that does not fit is not sent (cannot happen: sized for kMaxLandmarks)
}

LivePageServer::LivePageServer() = default;
LivePageServer::~LivePageServer() { Stop(); }

Status LivePageServer::Start(const LivePageOptions& options, const LivePageRig& rig) {
  if (impl_)
    return Status::Error(StatusCode::kInternal, "http: the page server is already started");
  if (options.port < 0 || options.port > 65535) {
    return Status::Error(StatusCode::kInvalidArgument, "http: port %d is not in 0..65535",
                         options.port);
  }
  if (!(options.max_fps >= 0.5 && options.max_fps <= 60)) {
    return Status::Error(StatusCode::kInvalidArgument, "http: fps %g is not in 0.5..60",
                         options.max_fps);
  }
  if (options.max_clients < 1 || options.max_clients > 16) {
    return Status::Error(StatusCode::kInvalidArgument, "http: max clients %d is not in 1..16",
                         options.max_clients);
  }
  if (options.max_width < 1 || options.max_height < 1 || options.max_width > 8192 ||
      options.max_height > 8192) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "http: image size %dx%d is not within 8192x8192", options.max_width,
                         options.max_height);
  }
  if (!IsLoopback(options.host) && !options.allow_remote) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "http: %s is not a loopback address: the page shows the camera to "
                         "anyone who can reach it; add --http-allow-remote (a token is then "
                         "required in the URL) or listen on 127.0.0.1",
                         options.host.c_str());
  }
  if (rig.num_muscles < 0 || rig.num_muscles > kMaxMuscles || rig.num_vertices < 0 ||
      rig.num_triangles < 0 || (rig.num_muscles > 0 && (!rig.muscle_names || !rig.muscle_hi)) ||
      (rig.num_vertices > 0 && !rig.neutral_xyz) || (rig.num_triangles > 0 && !rig.triangles)) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "http: the rig given to the page is incomplete");
  }
  auto impl = std::make_unique<Impl>();
  impl->opts = options;
  impl->rig = rig;
  impl->requests = &requests_;
  if (impl->opts.token.empty() && !RandomToken(&impl->opts.token)) {
    return Status::Error(StatusCode::kIoError,
                         "http: cannot read /dev/urandom for the page's token");
  }
  for (char c : impl->opts.token) {
    const bool ok = (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                    c == '-' || c == '_';
    if (!ok || impl->opts.token.size() < 8 || impl->opts.token.size() > 64) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "http: the token must be 8..64 characters of [A-Za-z0-9_-]");
    }
  }
  const std::size_t pixels = static_cast<std::size_t>(options.max_width) * options.max_height;
  impl->slot_image.assign(pixels, 0);
  impl->image.assign(pixels, 0);
  impl->half.assign(pixels / 4 + 1, 0);
  impl->jpeg.Init(options.max_width, options.max_height, kJpegQuality);
  impl->slot_xyz.assign(static_cast<std::size_t>(rig.num_vertices) * 3, 0.0f);
  impl->xyz_msg.assign(LWS_PRE + 5 + impl->slot_xyz.size() * sizeof(float), 0);
  impl->state_msg.assign(LWS_PRE + kStateJsonBytes, 0);
  impl->ack_msg.assign(LWS_PRE + 128, 0);
  impl->BuildMesh();
  static_assert(LWS_PRE + 5 <= JpegGrayEncoder::kHeadroom, "JPEG headroom below LWS_PRE");

  lws_set_log_level(LLL_ERR, nullptr);
  lws_context_creation_info info;
  std::memset(&info, 0, sizeof(info));
  info.port = options.port;  // 0: the kernel picks a free port (tests)
  info.iface = impl->opts.host.c_str();
  info.protocols = kProtocols;
  info.user = impl.get();
  info.max_http_header_data = 2048;  // longer request headers are refused
  info.max_http_header_pool = static_cast<unsigned short>(options.max_clients + 4);
  info.timeout_secs = 10;
  info.options = LWS_SERVER_OPTION_VALIDATE_UTF8;
  if (options.host.find(':') == std::string::npos && options.host != "localhost") {
    info.options |= LWS_SERVER_OPTION_DISABLE_IPV6;
  }
  impl->context = lws_create_context(&info);
  if (!impl->context) {
    return Status::Error(StatusCode::kUnavailable,
                         "http: cannot listen on %s:%d (in use, or not an address of this machine)",
                         options.host.c_str(), options.port);
  }
  impl->bound_port = options.port;
  if (options.port == 0) {
    lws_vhost* vh = lws_get_vhost_by_name(impl->context, "default");
    impl->bound_port = vh ? lws_get_vhost_listen_port(vh) : 0;
  }
  Impl* raw = impl.get();
  impl->thread = std::thread([raw] {
    while (!raw->stop.load(std::memory_order_acquire)) {
      if (lws_service(raw->context, 0) < 0) break;
    }
  });
  impl_ = std::move(impl);
  const bool v6 = options.host.find(':') != std::string::npos;
  char url[256];
  std::snprintf(url, sizeof(url), "http://%s%s%s:%d/?token=%s", v6 ? "[" : "", options.host.c_str(),
                v6 ? "]" : "", impl_->bound_port, impl_->opts.token.c_str());
  url_ = url;
  return Status::Ok();
}

bool LivePageServer::Publish(const LiveSnapshot& snap, const GrayView* image,
                             const float* deformed_xyz) {
  Impl* impl = impl_.get();
  if (!impl) return false;
  const auto now = std::chrono::steady_clock::now();
  const auto period = std::chrono::duration<double>(1.0 / impl->opts.max_fps);
  if (impl->last_publish.time_since_epoch().count() != 0 && now - impl->last_publish < period) {
    return false;
  }
  std::unique_lock<std::mutex> lock(impl->slot_mutex, std::try_to_lock);
  if (!lock.owns_lock()) return false;
  impl->slot_snap = snap;
  impl->slot_w = impl->slot_h = 0;
  if (image && !image->empty() && image->width <= impl->opts.max_width &&
      image->height <= impl->opts.max_height) {
    for (int y = 0; y < image->height; ++y) {
      std::memcpy(impl->slot_image.data() + static_cast<std::size_t>(y) * image->width,
                  image->data + static_cast<std::size_t>(y) * image->stride_bytes,
                  static_cast<std::size_t>(image->width));
    }
    impl->slot_w = image->width;
    impl->slot_h = image->height;
  }
  impl->slot_has_xyz = deformed_xyz != nullptr && !impl->slot_xyz.empty();
  if (impl->slot_has_xyz) {
    std::memcpy(impl->slot_xyz.data(), deformed_xyz, impl->slot_xyz.size() * sizeof(float));
  }
  ++impl->slot_seq;
  impl->last_publish = now;
  lock.unlock();
  published_.fetch_add(1, std::memory_order_relaxed);
  lws_cancel_service(impl->context);  // wakes the service thread (a pipe write, no allocation)
  return true;
}

void LivePageServer::Stop() {
  if (!impl_) return;
  impl_->stop.store(true, std::memory_order_release);
  lws_cancel_service(impl_->context);
  if (impl_->thread.joinable()) impl_->thread.join();
  lws_context_destroy(impl_->context);
  impl_.reset();
}

bool LivePageSupportBuiltIn() { return true; }

int LivePageServer::port() const { return impl_ ? impl_->bound_port : 0; }
uint64_t LivePageServer::messages_sent() const { return impl_ ? impl_->sent.load() : 0; }
uint64_t LivePageServer::clients_refused() const { return impl_ ? impl_->refused.load() : 0; }

}  // namespace myoface::http
