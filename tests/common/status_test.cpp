#include "myoface/core/status.h"

#include <cstring>
#include <string>

#include <gtest/gtest.h>

using myoface::Status;
using myoface::StatusCode;

TEST(Status, DefaultIsOk) {
  Status s;
  EXPECT_TRUE(s.ok());
  EXPECT_STREQ(s.message(), "");
}

TEST(Status, ErrorCarriesFormattedMessage) {
  Status s = Status::Error(StatusCode::kParseError, "%s:%d: bad number '%s'", "rig.json", 12, "x");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kParseError);
  EXPECT_STREQ(s.message(), "rig.json:12: bad number 'x'");
}

TEST(Status, LongMessageIsTruncatedNotOverflowed) {
  std::string big(1000, 'a');
  Status s = Status::Error(StatusCode::kInternal, "%s", big.c_str());
  EXPECT_EQ(std::strlen(s.message()), Status::kMaxMessage - 1);
}

TEST(Status, ErrorWithOkCodeBecomesInternal) {
  Status s = Status::Error(StatusCode::kOk, "oops");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kInternal);
}
