// The iBUG-68 ranges: they tile 0..67 in order with the sizes of the 300-W scheme, and
// the corners the sinks and the eye estimator use sit where the scheme puts them.
#include "myoface/core/ibug68.h"

#include <gtest/gtest.h>

namespace myoface {
namespace {

TEST(Ibug68, RangesTileTheSixtyEightPointsInOrder) {
  const IbugRange parts[] = {kIbugJaw,        kIbugBrowRight,  kIbugBrowLeft,
                             kIbugNoseBridge, kIbugNoseBase,   kIbugEyeRight,
                             kIbugEyeLeft,    kIbugMouthOuter, kIbugMouthInner};
  const int sizes[] = {17, 5, 5, 4, 5, 6, 6, 12, 8};
  int next = 0;
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(parts[i].first, next) << "part " << i;
    EXPECT_EQ(parts[i].size(), sizes[i]) << "part " << i;
    next = parts[i].end;
  }
  EXPECT_EQ(next, kIbugPoints);
  EXPECT_EQ(kIbugPoints, 68);
}

TEST(Ibug68, NamedLandmarksFallInTheirRanges) {
  EXPECT_EQ(kIbugEyes.first, 36);
  EXPECT_EQ(kIbugEyes.last(), 47);
  EXPECT_EQ(kIbugMouth.first, 48);
  EXPECT_EQ(kIbugMouth.last(), 67);
  EXPECT_TRUE(kIbugEyeRight.contains(39));  // right inner corner
  EXPECT_TRUE(kIbugEyeLeft.contains(45));   // left outer corner
  EXPECT_FALSE(kIbugEyeLeft.contains(48));
  EXPECT_EQ(kIbugJaw.last(), 16);
}

}  // namespace
}  // namespace myoface
