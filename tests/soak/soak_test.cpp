// Soak: MYOFACE_SOAK_FRAMES (default 1 000 000) frames of synthetic landmarks through
// solver -> deformation -> all three encoders -> loopback UDP, as `myoface run` wires them,
// with periodic bad frames. Asserts: no heap allocation after init, no NaN/Inf in any
// state, vertex or decoded packet, the state is valid again after every bad frame, every
// datagram sent arrives and decodes, and RSS does not grow.
//
// Landmark frames: the default rig's feature points at random contractions and head poses,
// projected with a weak-perspective camera (4096 distinct frames, cycled), plus cheap
// per-frame noise. Bad frames every 1000: a NaN point (500), no face (600), a 150 px jump
// of the whole face (700) and a zero-size face (800).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include "alloc_counter.h"
#include "myoface/platform/sinks/myoface_decoder.h"
#include "myoface/platform/sinks/openseeface_packet.h"
#include "myoface/platform/sinks/udp_receiver.h"
#include "myoface/platform/sinks/udp_stream_sink.h"
#include "myoface/platform/sinks/vmc_decoder.h"
#include "myoface/runtime/arena.h"
#include "myoface/runtime/default_rig.h"
#include "myoface/runtime/deformer.h"
#include "myoface/runtime/rig_loader.h"
#include "myoface/runtime/rig_solver_binding.h"
#include "myoface/solver/contraction_solver.h"

namespace myoface {
namespace {

constexpr int kDistinctFrames = 4096;
constexpr int kBadPeriod = 1000;
constexpr int kBadNan = 500, kBadNoFace = 600, kBadJump = 700, kBadZeroSize = 800;
// Frames after a bad frame during which the state may still be invalid or settling.
constexpr int kRecoveryFrames = 30;

uint64_t FramesFromEnv() {
  const char* env = std::getenv("MYOFACE_SOAK_FRAMES");
  if (env == nullptr || env[0] == '\0') return 1000000;
  return std::strtoull(env, nullptr, 10);
}

long ResidentPages() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  long size = 0, resident = 0;
  if (f == nullptr) return -1;
  if (std::fscanf(f, "%ld %ld", &size, &resident) != 2) resident = -1;
  std::fclose(f);
  return resident;
}

bool AllFinite(const float* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

bool StateFinite(const FaceState& s) {
  return std::isfinite(s.residual_px) && std::isfinite(s.top_confidence) &&
         AllFinite(s.contraction, s.num_muscles) &&
         AllFinite(s.expression_weight, s.num_expressions) &&
         AllFinite(s.au_intensity, s.num_action_units) && std::isfinite(s.eye_closure_left) &&
         std::isfinite(s.eye_closure_right) && std::isfinite(s.jaw_open) &&
         AllFinite(reinterpret_cast<const float*>(&s.pose), sizeof(s.pose) / sizeof(float));
}

// Model -> camera rotation (docs/solver.md: model x left, y up, z out; image y down).
void Rotation(float yaw, float pitch, float roll, float r[9]) {
  const float cy = std::cos(yaw), sy = std::sin(yaw), cp = std::cos(pitch), sp = std::sin(pitch);
  const float cr = std::cos(roll), sr = std::sin(roll);
  // Ry * Rx * Rz
  const float ry[9] = {cy, 0, sy, 0, 1, 0, -sy, 0, cy};
  const float rx[9] = {1, 0, 0, 0, cp, -sp, 0, sp, cp};
  const float rz[9] = {cr, -sr, 0, sr, cr, 0, 0, 0, 1};
  float t[9], u[9];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      t[3 * i + j] = 0;
      for (int k = 0; k < 3; ++k) t[3 * i + j] += ry[3 * i + k] * rx[3 * k + j];
    }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      u[3 * i + j] = 0;
      for (int k = 0; k < 3; ++k) u[3 * i + j] += t[3 * i + k] * rz[3 * k + j];
    }
  const float frontal[3] = {1, -1, -1};  // diag(1, -1, -1): model to image axes
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r[3 * i + j] = frontal[i] * u[3 * i + j];
}

struct Pipeline {
  std::vector<unsigned char> rig_buffer, scratch_buffer;
  std::unique_ptr<Arena> rig_arena, scratch;
  const Rig* rig = nullptr;
  RigSolverBinding binding;
  ContractionSolver solver;
  Deformer deformer;
  std::vector<const char*> muscle_names, expression_names;
  StreamNames names;
};

TEST(Soak, MillionFramesThroughSolverDeformerEncodersAndUdp) {
  const uint64_t total_frames = FramesFromEnv();
  ASSERT_GT(total_frames, 2u * kBadPeriod) << "MYOFACE_SOAK_FRAMES too small";
  auto p = std::make_unique<Pipeline>();

  // ---- init: rig, binding, solver, deformer (allocation allowed) ----
  std::size_t blob_size = 0;
  const uint8_t* blob = DefaultRigBlob(&blob_size);
  std::size_t bytes = 0;
  ASSERT_TRUE(RigArenaBytes(blob, blob_size, &bytes).ok());
  p->rig_buffer.resize(bytes + 64);
  p->rig_arena = std::make_unique<Arena>(p->rig_buffer.data(), p->rig_buffer.size());
  Status st = LoadRig(blob, blob_size, p->rig_arena.get(), &p->rig);
  ASSERT_TRUE(st.ok()) << st.message();
  const Rig& rig = *p->rig;
  p->scratch_buffer.resize(RigSolverBinding::ArenaBytes(rig) + Deformer::ArenaBytes(rig));
  p->scratch = std::make_unique<Arena>(p->scratch_buffer.data(), p->scratch_buffer.size());
  st = p->binding.Init(rig, p->scratch.get());
  ASSERT_TRUE(st.ok()) << st.message();
  st = p->deformer.Init(rig, p->scratch.get());
  ASSERT_TRUE(st.ok()) << st.message();
  const SolverModel& model = p->binding.model();
  SolverConfig config;
  st = p->solver.Init(model, config);
  ASSERT_TRUE(st.ok()) << st.message();
  const int M = model.num_muscles, L = model.num_points;

  // ---- precomputed landmark frames ----
  std::mt19937 rng(20261213);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  auto frames = std::make_unique<Landmarks[]>(kDistinctFrames);
  std::vector<float> c(M), xyz(static_cast<std::size_t>(L) * 3);
  constexpr float kDeg = 3.14159265f / 180.0f;
  for (int f = 0; f < kDistinctFrames; ++f) {
    for (int m = 0; m < M; ++m) c[m] = model.lo[m] + 0.6f * unit(rng) * (model.hi[m] - model.lo[m]);
    p->binding.Evaluate(c.data(), xyz.data(), nullptr);
    float r[9];
    Rotation((unit(rng) - 0.5f) * 40 * kDeg, (unit(rng) - 0.5f) * 30 * kDeg,
             (unit(rng) - 0.5f) * 20 * kDeg, r);
    const float s = 1.2f + 0.4f * unit(rng), tx = 300 + 40 * unit(rng), ty = 220 + 40 * unit(rng);
    Landmarks& lm = frames[f];
    lm.count = 68;
    for (int k = 0; k < 68; ++k) {
      lm.x_px[k] = lm.y_px[k] = std::nanf("");
      lm.confidence[k] = 0;
    }
    for (int k = 0; k < L; ++k) {
      const int idx = model.landmark_index[k];
      if (idx < 0 || idx >= 68) continue;
      const float* X = &xyz[3 * k];
      lm.x_px[idx] = s * (r[0] * X[0] + r[1] * X[1] + r[2] * X[2]) + tx;
      lm.y_px[idx] = s * (r[3] * X[0] + r[4] * X[1] + r[5] * X[2]) + ty;
      lm.confidence[idx] = 1;
    }
    lm.success = true;
    lm.image_width = 640;
    lm.image_height = 480;
  }
  int first_mapped = -1;
  for (int k = 0; k < L && first_mapped < 0; ++k) {
    if (model.landmark_index[k] >= 0 && model.landmark_index[k] < 68)
      first_mapped = model.landmark_index[k];
  }
  ASSERT_GE(first_mapped, 0) << "the default rig maps no feature point to an iBUG landmark";

  // ---- sinks: the three encoders to loopback receivers, and one to a closed port ----
  for (int i = 0; i < rig.num_muscles(); ++i) p->muscle_names.push_back(rig.muscle(i).name);
  for (int e = 0; e < rig.num_expressions(); ++e)
    p->expression_names.push_back(rig.expression(e).name);
  p->names.rig_name = rig.name();
  p->names.num_muscles = rig.num_muscles();
  p->names.muscle_names = p->muscle_names.data();
  p->names.num_expressions = rig.num_expressions();
  p->names.expression_names = p->expression_names.data();
  const sinks::Protocol protocols[3] = {sinks::Protocol::kMyoface, sinks::Protocol::kVmc,
                                        sinks::Protocol::kOpenSeeFace};
  sinks::UdpReceiver receivers[3];
  sinks::UdpStreamSink udp[4];
  char destinations[4][64];
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(receivers[i].Bind("127.0.0.1", 0).ok());
    std::snprintf(destinations[i], sizeof destinations[i], "127.0.0.1:%u", receivers[i].port());
  }
  {
    sinks::UdpReceiver closed;
    ASSERT_TRUE(closed.Bind("127.0.0.1", 0).ok());
    std::snprintf(destinations[3], sizeof destinations[3], "127.0.0.1:%u", closed.port());
  }  // closed here: nothing listens on that port any more
  for (int i = 0; i < 4; ++i) {
    sinks::UdpSinkConfig cfg;
    cfg.protocol = protocols[i % 3];
    cfg.destination = destinations[i];
    cfg.encoder.send_landmarks = true;
    st = udp[i].Init(cfg, p->names, nullptr);
    ASSERT_TRUE(st.ok()) << st.message();
  }
  auto myo_decoder = std::make_unique<sinks::MyofaceDecoder>();
  auto myo_datagram = std::make_unique<sinks::MyofaceDatagram>();
  auto vmc_datagram = std::make_unique<sinks::VmcDatagram>();
  auto osf_faces = std::make_unique<sinks::OpenSeeFaceFace[]>(sinks::kOpenSeeFaceMaxFaces);
  std::vector<uint8_t> rx(65536);
  std::vector<float> vertices(static_cast<std::size_t>(rig.num_vertices()) * 3);
  auto state = std::make_unique<FaceState>();
  auto lm = std::make_unique<Landmarks>();

  uint64_t nonfinite_states = 0, nonfinite_vertices = 0, deform_errors = 0, send_errors = 0;
  uint64_t bad_expected_invalid_but_valid = 0, unrecovered = 0, received[3] = {},
           decode_errors[3] = {};
  uint64_t nonfinite_decoded = 0, truncated = 0;
  uint32_t noise = 12345u;
  long rss_after_warmup = -1;
  long rss_mid = -1;  // halfway: a leak grows RSS in the second half too
  uint64_t allocations = 0;
  constexpr uint64_t kWarmup =
      2 * kBadPeriod;  // every code path (bad frames too) runs once before counting
  const uint64_t mid_frame = std::max<uint64_t>(kWarmup, total_frames / 2);

  auto drain = [&]() {
    for (int i = 0; i < 3; ++i) {
      std::size_t n = 0;
      while (receivers[i].Receive(rx.data(), rx.size(), &n, 0) == sinks::ReceiveResult::kDatagram) {
        ++received[i];
        bool finite = true;
        if (i == 0) {
          if (!myo_decoder->Decode(rx.data(), n, myo_datagram.get()).ok()) {
            ++decode_errors[i];
            continue;
          }
          const sinks::MyofaceDatagram& d = *myo_datagram;
          finite = std::isfinite(d.time_s) && AllFinite(d.pose, sinks::schema::kPoseFloats) &&
                   AllFinite(d.muscles, d.num_muscles) &&
                   AllFinite(d.expression_weights, d.num_expressions) &&
                   AllFinite(d.au_intensity, d.num_action_units) && AllFinite(d.eyes_jaw, 3) &&
                   AllFinite(d.landmark_x, d.landmark_total) &&
                   AllFinite(d.landmark_y, d.landmark_total);
        } else if (i == 1) {
          if (!sinks::DecodeVmc(rx.data(), n, vmc_datagram.get()).ok()) {
            ++decode_errors[i];
            continue;
          }
          const sinks::VmcDatagram& d = *vmc_datagram;
          finite = AllFinite(d.head_position, 3) && AllFinite(d.head_quat_xyzw, 4) &&
                   AllFinite(d.blend_value, d.num_blend);
        } else {
          int faces = 0;
          if (!sinks::DecodeOpenSeeFace(rx.data(), n, osf_faces.get(), sinks::kOpenSeeFaceMaxFaces,
                                        &faces)
                   .ok()) {
            ++decode_errors[i];
            continue;
          }
          finite = AllFinite(osf_faces[0].features, sinks::kOpenSeeFaceFeatures) &&
                   AllFinite(osf_faces[0].quaternion_xyzw, 4) &&
                   AllFinite(osf_faces[0].landmark_x, 68);
        }
        if (!finite) ++nonfinite_decoded;
      }
    }
  };

  for (uint64_t i = 0; i < total_frames; ++i) {
    if (i == kWarmup) {
      rss_after_warmup = ResidentPages();
    }
    if (i == mid_frame) {
      rss_mid = ResidentPages();
      allocations = test::AllocationsSoFar();
      test::SetCountingThisThread(true);
    }
    std::memcpy(lm.get(), &frames[i % kDistinctFrames], sizeof(Landmarks));
    for (int k = 0; k < 68; ++k) {  // +-0.5 px of LCG noise (NaN stays NaN)
      noise = noise * 1664525u + 1013904223u;
      lm->x_px[k] += static_cast<float>(noise >> 8) * (1.0f / 16777216.0f) - 0.5f;
      noise = noise * 1664525u + 1013904223u;
      lm->y_px[k] += static_cast<float>(noise >> 8) * (1.0f / 16777216.0f) - 0.5f;
    }
    lm->frame = i;
    lm->time_s = static_cast<double>(i) / 30.0;
    const int phase = static_cast<int>(i % kBadPeriod);
    bool expect_invalid = false;
    if (phase == kBadNan) {
      lm->x_px[first_mapped] = std::nanf("");
    } else if (phase == kBadNoFace) {
      lm->success = false;
      expect_invalid = true;
    } else if (phase == kBadJump) {
      for (int k = 0; k < 68; ++k) lm->x_px[k] += 150.0f;
    } else if (phase == kBadZeroSize) {
      for (int k = 0; k < 68; ++k) {
        if (!std::isnan(lm->x_px[k])) {
          lm->x_px[k] = 320.0f;
          lm->y_px[k] = 240.0f;
        }
      }
      expect_invalid = true;
    }
    if (!p->solver.Solve(*lm, state.get()).ok()) ++send_errors;
    if (!StateFinite(*state)) ++nonfinite_states;
    if (expect_invalid && state->valid) ++bad_expected_invalid_but_valid;
    const bool settled = !(phase >= kBadNan && phase < kBadZeroSize + kRecoveryFrames &&
                           (phase - kBadNan) % 100 < kRecoveryFrames) &&
                         i >= kRecoveryFrames;
    if (settled && !state->valid) ++unrecovered;
    if (!p->deformer.Deform(state->contraction, vertices.data()).ok()) ++deform_errors;
    if (!AllFinite(vertices.data(), static_cast<int>(vertices.size()))) ++nonfinite_vertices;
    StreamFrame frame;
    frame.state = state.get();
    frame.landmarks = lm.get();
    frame.unix_time_s = 1.7e9 + static_cast<double>(i) / 30.0;
    for (auto& sink : udp) {
      if (!sink.Send(frame).ok()) ++send_errors;
    }
    drain();
  }
  test::SetCountingThisThread(false);
  allocations = test::AllocationsSoFar() - allocations;
  const long rss_end = ResidentPages();
  drain();

  EXPECT_EQ(allocations, 0u) << "heap allocations after init";
  EXPECT_EQ(nonfinite_states, 0u);
  EXPECT_EQ(nonfinite_vertices, 0u);
  EXPECT_EQ(nonfinite_decoded, 0u);
  EXPECT_EQ(deform_errors, 0u);
  EXPECT_EQ(send_errors, 0u) << "Solve/Send returned an error (misuse)";
  EXPECT_EQ(bad_expected_invalid_but_valid, 0u) << "no-face / zero-size frames reported valid";
  EXPECT_EQ(unrecovered, 0u)
      << "clean frames with an invalid state (not recovered after a bad frame)";
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(decode_errors[i], 0u) << sinks::ProtocolName(protocols[i]);
    EXPECT_EQ(received[i], udp[i].stats().datagrams_sent) << sinks::ProtocolName(protocols[i]);
    EXPECT_GE(received[i], total_frames) << sinks::ProtocolName(protocols[i]);
  }
  // The closed port: every send after the first ICMP reply is counted as refused, never fatal.
  EXPECT_GT(udp[3].stats().count(sinks::SendErrorKind::kRefused), 0u);
  EXPECT_EQ(udp[3].frames(), total_frames);
  ASSERT_GT(rss_after_warmup, 0);
  // No growth with the frames: the second half of the run must not grow RSS beyond
  // page-granular noise (a leak of even a few bytes per frame is thousands of pages over
  // it). From the warmup on, a one-time settling of a few tens of pages is allowed:
  // stack and code pages first touched after the warmup, and under AddressSanitizer the
  // sanitizer's own metadata (seen natively: +30 pages at 100 000 and at 300 000 frames
  // alike; under ASan +19 over 5 000 frames, +34 over 60 000; no allocation of ours, which
  // the native run asserts above).
  // Under ASan the sanitizer's metadata keeps creeping (+14 pages from 10 000 to 20 000
  // frames seen), so its bounds are wider; the native run is the leak check.
#if defined(__SANITIZE_ADDRESS__)
  constexpr long kSecondHalfSlack = 48, kTotalSlack = 128;
#else
  constexpr long kSecondHalfSlack = 16, kTotalSlack = 64;
#endif
  ASSERT_GT(rss_mid, 0);
  EXPECT_LE(rss_end - rss_mid, kSecondHalfSlack) << "RSS grew in the second half of the run, from "
                                                 << rss_mid << " to " << rss_end << " pages";
  EXPECT_LE(rss_end - rss_after_warmup, kTotalSlack)
      << "RSS grew from " << rss_after_warmup << " to " << rss_end << " pages";
  std::printf(
      "soak: %llu frames, received myoface %llu / vmc %llu / osf %llu datagrams, "
      "closed port refused %llu, RSS %ld -> %ld pages\n",
      static_cast<unsigned long long>(total_frames), static_cast<unsigned long long>(received[0]),
      static_cast<unsigned long long>(received[1]), static_cast<unsigned long long>(received[2]),
      static_cast<unsigned long long>(udp[3].stats().count(sinks::SendErrorKind::kRefused)),
      rss_after_warmup, rss_end);
  std::printf("soak: RSS %ld pages at the warmup, %ld halfway, %ld at the end\n", rss_after_warmup,
              rss_mid, rss_end);
  (void)truncated;
}

}  // namespace
}  // namespace myoface
