// Regression test for the rig JSON bug fuzz_rig_json found: nlohmann::json throws
// out_of_range (not parse_error) for a number that overflows a double, and
// ParseRigJson only caught parse_error, so `1e400` in a rig file reached std::terminate.
// The input itself is corpus/rig_json/regression_number_overflow.json.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "myoface/rigc/rig_json.h"

namespace myoface::rigc {
namespace {

TEST(RigJsonRegression, NumberOverflowIsAParseErrorNamingTheFile) {
  RigSource source;
  const Status st =
      ParseRigJson(R"({"format": "myoface-rig", "version": 1e400})", "overflow.json", &source);
  EXPECT_EQ(st.code(), StatusCode::kParseError) << st.message();
  EXPECT_NE(std::strstr(st.message(), "overflow.json"), nullptr) << st.message();
}

}  // namespace
}  // namespace myoface::rigc
