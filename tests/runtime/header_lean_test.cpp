// Header-lean check: this binary is compiled with only runtime/, solver/ and core/include
// on the include path (no Eigen, no other third-party directory) and with a generated
// translation unit per public runtime header (see
// CMakeLists.txt). If any public header pulled in a third-party header, the build fails.
#include <gtest/gtest.h>

#include "myoface/runtime/arena.h"
#include "myoface/runtime/deformer.h"
#include "myoface/runtime/rig.h"

#if defined(EIGEN_WORLD_VERSION) || defined(EIGEN_CORE_H)
#error "a public runtime header included Eigen"
#endif

namespace myoface {
namespace {

TEST(HeaderLean, PublicHeadersAreSelfContainedAndStdOnly) {
  // Inline parts of the public API work without linking the library.
  EXPECT_EQ(Arena::AlignUp(17, 16), 32u);
  EXPECT_EQ(Arena::AlignUp(32, 16), 32u);
  EXPECT_EQ(sizeof(InfluenceEntry), 16u);
  EXPECT_EQ(sizeof(VertexWeight), 8u);
  EXPECT_NE(static_cast<int>(DeformMode::kTables), static_cast<int>(DeformMode::kSequential));
}

}  // namespace
}  // namespace myoface
