// The base tier needs nothing but the standard library: this binary is compiled with only
// core/include on the include path, plus one generated translation unit per core header
// (CMakeLists.txt) that fails to compile if the header drags in Eigen or heavy containers.
// What runs here are the inline parts, which must work without linking any library.
#include <gtest/gtest.h>

#include "myoface/core/face_state.h"
#include "myoface/core/landmarks.h"
#include "myoface/core/limits.h"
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
}

}  // namespace
}  // namespace myoface
