// Eyes on rendered faces of the default rig: the renderer turns the rig's eyeballs by a
// known gaze, the landmarks are the rig's iBUG points projected by the same view, the
// pupils come from the rendered pixels (PupilLocator, Timm & Barth) and openness and gaze
// from the solver's EyeEstimator. Recovered gaze against the angle the eyeballs were
// turned by; closed lids give no gaze; openness per eye holds under head pitch; the
// per-frame eye work allocates nothing.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "myoface/render/rig_render.h"
#include "myoface/runtime/arena.h"
#include "myoface/runtime/default_rig.h"
#include "myoface/runtime/deformer.h"
#include "myoface/runtime/pupil_locator.h"
#include "myoface/runtime/rig_loader.h"
#include "myoface/runtime/rig_solver_binding.h"
#include "myoface/solver/contraction_solver.h"

namespace myoface {
namespace {

// Recovered gaze within these of the rendered one (degrees), both eyes. The budget: the
// pupil is found to ~1 patch pixel (the eye spans ~54 image pixels here, the patch 32
// columns: 1.7 px), and an eyeball radius of ~27 px turns that into ~3.7 deg. Pitch is looser: the
// upper lid hides the top of the iris's edge, more so looking up, so the gradients pull the centre
// down (measured: level gaze reads ~-2 deg, +12 deg reads +0.5..+6 deg).
constexpr double kYawToleranceDeg = 6.0;
constexpr double kPitchToleranceDeg = 12.0;

class EyeGaze : public ::testing::Test {
 protected:
  void SetUp() override {
    size_t size = 0;
    const uint8_t* blob = DefaultRigBlob(&size);
    size_t rig_bytes = 0;
    ASSERT_TRUE(RigArenaBytes(blob, size, &rig_bytes).ok());
    rig_buffer_.assign(rig_bytes + 64, 0);
    rig_arena_ = std::make_unique<Arena>(rig_buffer_.data(), rig_buffer_.size());
    ASSERT_TRUE(LoadRig(blob, size, rig_arena_.get(), &rig_).ok());
    binding_buffer_.assign(RigSolverBinding::ArenaBytes(*rig_), 0);
    binding_arena_ = std::make_unique<Arena>(binding_buffer_.data(), binding_buffer_.size());
    binding_ = std::make_unique<RigSolverBinding>();
    ASSERT_TRUE(binding_->Init(*rig_, binding_arena_.get()).ok());
    ASSERT_GE(binding_->model().pupil_point_left, 0) << "the default rig has pupil points";
    ASSERT_GE(binding_->model().pupil_point_right, 0);
    SolverConfig config;
    config.smoothing.enabled = false;
    solver_ = std::make_unique<ContractionSolver>();
    ASSERT_TRUE(solver_->Init(binding_->model(), config).ok());
    state_ = std::make_unique<FaceState>();
    lm_ = std::make_unique<Landmarks>();
    locator_ = std::make_unique<PupilLocator>();
  }

  int Muscle(const char* name) const {
    for (int m = 0; m < rig_->num_muscles(); ++m) {
      if (std::strcmp(rig_->muscle(m).name, name) == 0) return m;
    }
    ADD_FAILURE() << "no muscle " << name;
    return 0;
  }

  // Renders the rig posed by `c` (null: neutral) with the head at yaw/pitch and the eyes
  // turned by the gaze, into gray_ and lm_ (the iBUG points projected, pixel centres at
  // integers like a detector's).
  void Render(const float* c, double head_yaw, double head_pitch, double gaze_yaw,
              double gaze_pitch) {
    render::RigRenderOptions ro;
    ro.yaw_deg = head_yaw;
    ro.pitch_deg = head_pitch;
    ro.gaze_yaw_deg = gaze_yaw;
    ro.gaze_pitch_deg = gaze_pitch;
    render::RgbImage image;
    ASSERT_TRUE(render::RenderRig(*rig_, c, ro, &image).ok());
    gray_.resize(static_cast<size_t>(image.width) * image.height);
    for (int y = 0; y < image.height; ++y) {
      for (int x = 0; x < image.width; ++x) {
        const uint8_t* p = image.At(x, y);
        gray_[static_cast<size_t>(y) * image.width + x] =
            static_cast<uint8_t>((299 * p[0] + 587 * p[1] + 114 * p[2]) / 1000);
      }
    }
    view_.data = gray_.data();
    view_.width = image.width;
    view_.height = image.height;
    view_.stride_bytes = image.width;
    // The same view the renderer fitted, applied to the posed feature points.
    std::vector<float> xyz(static_cast<size_t>(rig_->num_vertices()) * 3);
    if (c != nullptr) {
      std::vector<unsigned char> buffer(Deformer::ArenaBytes(*rig_));
      Arena arena(buffer.data(), buffer.size());
      Deformer deformer;
      ASSERT_TRUE(deformer.Init(*rig_, &arena).ok());
      ASSERT_TRUE(deformer.Deform(c, xyz.data()).ok());
    } else {
      std::memcpy(xyz.data(), rig_->neutral_xyz(), xyz.size() * sizeof(float));
    }
    const render::View view = render::FitView(rig_->neutral_xyz(), rig_->num_vertices(), ro.width,
                                              ro.height, head_yaw, head_pitch, ro.fill);
    *lm_ = Landmarks();
    lm_->count = 68;
    lm_->success = true;
    lm_->image_width = image.width;
    lm_->image_height = image.height;
    lm_->frame = frame_;
    lm_->time_s = frame_ / 30.0;
    ++frame_;
    for (int k = 0; k < rig_->num_feature_points(); ++k) {
      const RigFeaturePoint& f = rig_->feature_point(k);
      if (f.ibug < 0 || f.ibug >= 68) continue;
      const auto p = view.Project(&xyz[3 * static_cast<size_t>(f.vertex)]);
      lm_->x_px[f.ibug] = static_cast<float>(p[0] - 0.5);
      lm_->y_px[f.ibug] = static_cast<float>(p[1] - 0.5);
      lm_->confidence[f.ibug] = 1.0f;
    }
  }

  void Solve() {
    locator_->Locate(view_, lm_.get());
    ASSERT_TRUE(solver_->Solve(*lm_, state_.get()).ok());
    ASSERT_TRUE(state_->valid);
  }

  std::vector<unsigned char> rig_buffer_, binding_buffer_;
  std::unique_ptr<Arena> rig_arena_, binding_arena_;
  const Rig* rig_ = nullptr;
  std::unique_ptr<RigSolverBinding> binding_;
  std::unique_ptr<ContractionSolver> solver_;
  std::unique_ptr<FaceState> state_;
  std::unique_ptr<Landmarks> lm_;
  std::unique_ptr<PupilLocator> locator_;
  std::vector<uint8_t> gray_;
  GrayView view_;
  uint64_t frame_ = 0;
};

TEST_F(EyeGaze, RecoversTheRenderedGazeOfBothEyes) {
  double worst_yaw = 0.0, worst_pitch = 0.0, sum_yaw = 0.0, sum_pitch = 0.0;
  int n = 0;
  for (double head_yaw : {0.0, 20.0}) {
    for (double gy : {-25.0, -12.0, 0.0, 12.0, 25.0}) {
      for (double gp : {-12.0, 0.0, 12.0}) {
        Render(nullptr, head_yaw, 0.0, gy, gp);
        Solve();
        for (const EyeState* e : {&state_->eye_left, &state_->eye_right}) {
          ASSERT_TRUE(e->pupil_found) << "head " << head_yaw << " gaze " << gy << "," << gp;
          ASSERT_TRUE(e->gaze_valid);
          const double ey = e->gaze_yaw_deg - gy, ep = e->gaze_pitch_deg - gp;
          std::printf("head %5.1f gaze %6.1f %6.1f -> %6.2f %6.2f (%s)\n", head_yaw, gy, gp,
                      e->gaze_yaw_deg, e->gaze_pitch_deg, e == &state_->eye_left ? "L" : "R");
          EXPECT_LE(std::fabs(ey), kYawToleranceDeg)
              << "yaw, head " << head_yaw << " gaze " << gy << "," << gp;
          EXPECT_LE(std::fabs(ep), kPitchToleranceDeg)
              << "pitch, head " << head_yaw << " gaze " << gy << "," << gp;
          worst_yaw = std::max(worst_yaw, std::fabs(ey));
          worst_pitch = std::max(worst_pitch, std::fabs(ep));
          sum_yaw += std::fabs(ey);
          sum_pitch += std::fabs(ep);
          ++n;
        }
      }
    }
  }
  std::printf(
      "gaze error over %d eyes: yaw mean %.2f worst %.2f deg, pitch mean %.2f worst %.2f deg\n", n,
      sum_yaw / n, worst_yaw, sum_pitch / n, worst_pitch);
}

TEST_F(EyeGaze, ClosedLidsGiveNoGazeAndWinksArePerEye) {
  std::vector<float> c(static_cast<size_t>(rig_->num_muscles()), 0.0f);
  const int bl = Muscle("blink_L"), br = Muscle("blink_R");
  // Both closed.
  c[static_cast<size_t>(bl)] = rig_->muscle(bl).range_hi;
  c[static_cast<size_t>(br)] = rig_->muscle(br).range_hi;
  Render(c.data(), 0.0, 0.0, 10.0, 0.0);
  Solve();
  EXPECT_FALSE(state_->eye_left.gaze_valid);
  EXPECT_FALSE(state_->eye_right.gaze_valid);
  EXPECT_LT(state_->eye_left.openness, 0.15f);
  EXPECT_LT(state_->eye_right.openness, 0.15f);
  // The subject's left eye closed, the right open.
  c[static_cast<size_t>(br)] = 0.0f;
  Render(c.data(), 0.0, 0.0, 10.0, 0.0);
  Solve();
  EXPECT_FALSE(state_->eye_left.gaze_valid);
  EXPECT_LT(state_->eye_left.openness, 0.15f);
  EXPECT_TRUE(state_->eye_right.gaze_valid);
  EXPECT_GT(state_->eye_right.openness, 0.85f);
}

TEST_F(EyeGaze, OpennessPerEyeHoldsUnderHeadPitch) {
  std::vector<float> c(static_cast<size_t>(rig_->num_muscles()), 0.0f);
  const int bl = Muscle("blink_L");
  for (double pitch : {-25.0, -12.0, 0.0, 12.0, 25.0}) {
    c[static_cast<size_t>(bl)] = 0.0f;
    Render(c.data(), 10.0, pitch, 0.0, 0.0);
    Solve();
    std::printf("pitch %5.1f open: L %.3f R %.3f\n", pitch, state_->eye_left.openness,
                state_->eye_right.openness);
    EXPECT_GT(state_->eye_left.openness, 0.85f) << "pitch " << pitch;
    EXPECT_GT(state_->eye_right.openness, 0.85f) << "pitch " << pitch;
    c[static_cast<size_t>(bl)] = rig_->muscle(bl).range_hi;
    Render(c.data(), 10.0, pitch, 0.0, 0.0);
    Solve();
    std::printf("pitch %5.1f left shut: L %.3f R %.3f\n", pitch, state_->eye_left.openness,
                state_->eye_right.openness);
    EXPECT_LT(state_->eye_left.openness, 0.15f) << "pitch " << pitch;
    EXPECT_GT(state_->eye_right.openness, 0.85f) << "pitch " << pitch;
  }
}

TEST_F(EyeGaze, PupilsAndEyesAllocateNothingPerFrame) {
  Render(nullptr, 10.0, 5.0, 8.0, -5.0);
  Solve();  // warm
  test::AllocCounter counter;
  for (int i = 0; i < 20; ++i) {
    lm_->time_s += 1.0 / 30.0;
    locator_->Locate(view_, lm_.get());
    ASSERT_TRUE(solver_->Solve(*lm_, state_.get()).ok());
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(state_->eye_left.gaze_valid);
}

}  // namespace
}  // namespace myoface
