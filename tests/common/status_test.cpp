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

TEST(Status, AnErrorPrefixNamesItsModuleOnce) {
  constexpr myoface::ErrorPrefix kCorrupt{StatusCode::kCorrupt, ".myo"};
  Status s = kCorrupt("section %u is out of the blob", 3u);
  EXPECT_EQ(s.code(), StatusCode::kCorrupt);
  EXPECT_STREQ(s.message(), ".myo: section 3 is out of the blob");
  // No prefix (null or empty): the text alone, as Status::Error would give it.
  const myoface::ErrorPrefix none{StatusCode::kIoError, nullptr};
  const myoface::ErrorPrefix empty{StatusCode::kIoError, ""};
  const myoface::ErrorPrefix ok_code{StatusCode::kOk, "p"};
  EXPECT_STREQ(none("x %d", 1).message(), "x 1");
  EXPECT_STREQ(empty("x %d", 1).message(), "x 1");
  EXPECT_EQ(ok_code("y").code(), StatusCode::kInternal);
}

TEST(Status, APrefixedMessageIsTruncatedAsOneMessage) {
  const std::string big(1000, 'a');
  // A prefix longer than the message buffer: truncated, terminated, nothing overflows.
  const myoface::ErrorPrefix long_prefix{StatusCode::kInternal, big.c_str()};
  Status s = long_prefix("%s", "tail");
  EXPECT_EQ(std::strlen(s.message()), Status::kMaxMessage - 1);
  // A long text after a short prefix: the prefix stays, the text is cut at the end.
  const myoface::ErrorPrefix rig{StatusCode::kInternal, "rig"};
  Status t = rig("%s", big.c_str());
  EXPECT_EQ(std::strlen(t.message()), Status::kMaxMessage - 1);
  EXPECT_EQ(std::string(t.message()).rfind("rig: aaa", 0), 0u);
}
