// Zero heap use per frame: the solver is compiled with EIGEN_RUNTIME_NO_MALLOC and
// assertions (this binary links that build), Eigen's malloc is forbidden around Solve, and
// the allocation counter sees no operator new / malloc on this thread.
#include <memory>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include "alloc_counter.h"
#include "myoface/solver/contraction_solver.h"
#include "solver_test_frames.h"
#include "synthetic_face.h"

namespace myoface {
namespace {

using test::SyntheticFace;

#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "this test must be built with EIGEN_RUNTIME_NO_MALLOC"
#endif

TEST(SolverNoMalloc, EigenGuardIsLive) {
  // The guard works in this build: a dynamic allocation aborts while forbidden.
  Eigen::internal::set_is_malloc_allowed(false);
  EXPECT_DEATH(
      {
        Eigen::MatrixXf m(50, 50);
        m.setZero();
      },
      "");
  Eigen::internal::set_is_malloc_allowed(true);
}

void RunFrames(SolverMethod method, bool smoothing) {
  SyntheticFace face;
  SolverConfig config;
  config.method = method;
  config.smoothing.enabled = smoothing;
  ContractionSolver solver;
  ASSERT_TRUE(solver.Init(face.model(), config).ok());
  // Frames prepared before counting: valid ones with varying expression/pose, then bad ones.
  constexpr int kFrames = 12;
  auto frames = std::make_unique<Landmarks[]>(kFrames);
  std::mt19937 rng(3);
  for (int f = 0; f < kFrames; ++f) {
    float c[SyntheticFace::kMuscles] = {};
    c[f % 7] = 0.5f;
    c[SyntheticFace::kJaw] = 0.1f * (f % 3);
    test::TruePose pose;
    pose.yaw_deg = 2.0f * f - 10.0f;
    test::RenderFace(face, c, pose, nullptr, 0.5f, &rng, &frames[f]);
    frames[f].time_s = f / 30.0;
  }
  frames[8].x_px[3] = NAN;     // invalid: hold path
  frames[9].count = 5;         // invalid: count mismatch
  frames[10].success = false;  // invalid: no face
  auto state = std::make_unique<FaceState>();
  ASSERT_TRUE(solver.Solve(frames[0], state.get()).ok());  // first frame outside too
  {
    test::AllocCounter counter;
    Eigen::internal::set_is_malloc_allowed(false);
    for (int f = 1; f < kFrames; ++f) {
      const Status s = solver.Solve(frames[f], state.get());
      ASSERT_TRUE(s.ok());
    }
    solver.Reset();
    const Status s = solver.Solve(frames[0], state.get());  // fresh start: affine pose init
    Eigen::internal::set_is_malloc_allowed(true);
    ASSERT_TRUE(s.ok());
    EXPECT_EQ(counter.count(), 0u) << counter.bytes() << " bytes";
  }
  EXPECT_TRUE(state->valid);
}

TEST(SolverNoMalloc, LeastSquaresWithSmoothing) {
  RunFrames(SolverMethod::kBoundedLeastSquares, true);
}
TEST(SolverNoMalloc, LeastSquaresWithoutSmoothing) {
  RunFrames(SolverMethod::kBoundedLeastSquares, false);
}
TEST(SolverNoMalloc, PaperEq4) { RunFrames(SolverMethod::kPaperEq4, true); }

}  // namespace
}  // namespace myoface
