// The base tier needs nothing but the standard library: this binary is compiled with only
// core/include on the include path, plus one generated translation unit per core header
// (CMakeLists.txt) that fails to compile if the header drags in Eigen or heavy containers.
// What runs here are the inline parts, which must work without linking any library.
#include <gtest/gtest.h>

#include "myoface/core/face_state.h"
#include "myoface/core/ibug68.h"
#include "myoface/core/landmarks.h"
#include "myoface/core/limits.h"
#include "myoface/core/math_constants.h"
#include "myoface/core/rotation.h"
#include "myoface/core/status.h"

namespace myoface {
namespace {

TEST(CoreHeaderLean, InlinePartsWorkWithoutAnyLibrary) {
  const Status ok;
  EXPECT_TRUE(ok.ok());
  EXPECT_STREQ(ok.message(), "");
  EXPECT_EQ(ok.code(), StatusCode::kOk);
  Landmarks lm;
  EXPECT_EQ(lm.count, 0);
  EXPECT_GE(kMaxLandmarks, 68);
  static_assert(kIbugMouth.end == kIbugPoints && kIbugPoints <= kMaxLandmarks,
                "iBUG-68 fits a frame");
  static_assert(kRadToDeg * kDegToRad > 0.999999 && kRadToDeg * kDegToRad < 1.000001, "degrees");
  const float z[3] = {0, 0, 1}, pivot[3] = {0, 0, 0}, p[3] = {1, 0, 0};
  float r[9], q[3];
  RotationMatrix(z, kHalfPiF, r);
  RotateAboutPivot(r, pivot, p, q);
  EXPECT_NEAR(q[0], 0.0f, 1e-6f);
  EXPECT_NEAR(q[1], 1.0f, 1e-6f);  // right-handed: x turns towards y about z
}

}  // namespace
}  // namespace myoface
