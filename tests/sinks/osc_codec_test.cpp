// The OSC 1.0 codec (platform/sinks/osc_writer, osc_reader): exact bytes for each
// argument type, padding and bundle sizes; an overflowing or misordered write is refused
// (never a partial packet); every malformed input is rejected with a reason. Where
// Debian's oscpack works (its osc::int32 is 4 bytes: x86-64, armhf) the writer's bytes
// are also checked against oscpack's, an independent implementation.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "osc_reader.h"
#include "osc_writer.h"

#if MYOFACE_TEST_WITH_OSCPACK
#include <oscpack/osc/OscOutboundPacketStream.h>
#include <oscpack/osc/OscReceivedElements.h>
#endif

namespace myoface::sinks {
namespace {

using Bytes = std::vector<uint8_t>;

Bytes B(const char* s, std::size_t n) { return Bytes(s, s + n); }

Bytes Written(const OscWriter& w, const uint8_t* buf) {
  EXPECT_TRUE(w.complete()) << (w.error() != nullptr ? w.error() : "unfinished");
  return Bytes(buf, buf + w.size());
}

std::string Hex(const Bytes& b) {
  std::string s;
  char x[4];
  for (uint8_t c : b) {
    std::snprintf(x, sizeof x, "%02x", c);
    s += x;
  }
  return s;
}

// A message with one argument of every type the encoders use.
void WriteAllTypes(OscWriter& w) {
  w.BeginMessage("/ab");
  w.Int32(0x01020304);
  w.Float(1.0f);
  w.Double(0.5);
  w.String("abc");
  w.String("wxyz");
  w.Int32(-2);
  w.TimeTag(0x0102030405060708ull);
  w.EndMessage();
}

const Bytes kAllTypes = [] {
  Bytes b =
      B("/ab\0"
        ",ifdssit\0\0\0",
        16);
  for (uint8_t c : {0x01, 0x02, 0x03, 0x04, 0x3f, 0x80, 0x00, 0x00, 0x3f, 0xe0, 0, 0, 0, 0, 0, 0})
    b.push_back(c);
  for (char c : std::string("abc\0wxyz\0\0\0\0", 12)) b.push_back(static_cast<uint8_t>(c));
  for (uint8_t c : {0xff, 0xff, 0xff, 0xfe, 1, 2, 3, 4, 5, 6, 7, 8}) b.push_back(c);
  return b;
}();

TEST(OscWriter, MessageBytesAreBigEndianAndPadded) {
  uint8_t buf[256];
  OscWriter w(buf, sizeof buf);
  WriteAllTypes(w);
  EXPECT_EQ(Hex(Written(w, buf)), Hex(kAllTypes));
}

TEST(OscWriter, StringsAndAddressesPadToFourWithAtLeastOneNul) {
  for (int len = 0; len <= 9; ++len) {
    uint8_t buf[64];
    std::memset(buf, 0xAA, sizeof buf);
    OscWriter w(buf, sizeof buf);
    const std::string s(static_cast<std::size_t>(len), 'x');
    const std::string addr = "/" + s;
    w.BeginMessage(addr.c_str());
    w.String(s.c_str());
    w.EndMessage();
    const std::size_t padded_addr = (addr.size() + 4) & ~std::size_t{3};
    const std::size_t padded_s = (s.size() + 4) & ~std::size_t{3};
    ASSERT_TRUE(w.complete());
    ASSERT_EQ(w.size(), padded_addr + 4 + padded_s) << len;
    for (std::size_t i = addr.size(); i < padded_addr; ++i)
      EXPECT_EQ(buf[i], 0) << "address pad " << i;
    EXPECT_EQ(0, std::memcmp(buf + padded_addr, ",s\0\0", 4));
    for (std::size_t i = padded_addr + 4 + s.size(); i < w.size(); ++i)
      EXPECT_EQ(buf[i], 0) << "string pad " << i;
  }
}

TEST(OscWriter, EmptyMessageHasACommaTagString) {
  uint8_t buf[16];
  OscWriter w(buf, sizeof buf);
  w.BeginMessage("/VMC/Ext/Blend/Apply");  // 20 chars + NUL -> 24: does not fit 16
  w.EndMessage();
  EXPECT_FALSE(w.ok());
  OscWriter v(buf, sizeof buf);
  v.BeginMessage("/a");
  v.EndMessage();
  EXPECT_EQ(Hex(Written(v, buf)), Hex(B("/a\0\0,\0\0\0", 8)));
}

TEST(OscWriter, TagStringGrowsAcrossFourByteBoundaries) {
  // 0..9 int arguments: the tag string is ",", tags, NUL padded (4, 4, 4, 8, 8, 8, 8, 12...).
  for (int n = 0; n <= 9; ++n) {
    uint8_t buf[128];
    OscWriter w(buf, sizeof buf);
    w.BeginMessage("/i");
    for (int i = 0; i < n; ++i) w.Int32(i + 1);
    w.EndMessage();
    const std::size_t tag_bytes = (static_cast<std::size_t>(n) + 2 + 3) & ~std::size_t{3};
    ASSERT_TRUE(w.complete());
    ASSERT_EQ(w.size(), 4 + tag_bytes + 4u * n);
    EXPECT_EQ(buf[4], ',');
    for (int i = 0; i < n; ++i) EXPECT_EQ(buf[5 + i], 'i');
    for (std::size_t i = 5 + n; i < 4 + tag_bytes; ++i) EXPECT_EQ(buf[i], 0);
    for (int i = 0; i < n; ++i)
      EXPECT_EQ(OscLoad32(buf + 4 + tag_bytes + 4 * i), static_cast<uint32_t>(i + 1));
  }
}

// A bundle: timetag, a message, a nested bundle holding a message, another message.
void WriteNested(OscWriter& w) {
  w.BeginBundle(0x0000000100000002ull);
  w.BeginMessage("/x");
  w.Float(2.0f);
  w.EndMessage();
  w.BeginBundle(1);
  w.BeginMessage("/yy");
  w.String("s");
  w.EndMessage();
  w.EndBundle();
  w.BeginMessage("/z");
  w.EndMessage();
  w.EndBundle();
}

TEST(OscWriter, BundleElementSizesArePatchedIn) {
  uint8_t buf[256];
  OscWriter w(buf, sizeof buf);
  WriteNested(w);
  // One literal, not a vector grown by insert(): GCC 12 at -O3 for armhf warns
  // (-Warray-bounds, a false positive) on inlined vector inserts of short byte strings.
  const Bytes want =
      B("#bundle\0\0\0\0\1\0\0\0\2"            // the outer bundle's header (16)
        "\0\0\0\x0c/x\0\0,f\0\0\x40\0\0\0"     // its first element, 12 bytes
        "\0\0\0\x20#bundle\0\0\0\0\0\0\0\0\1"  // the nested bundle, 32 bytes
        "\0\0\0\x0c/yy\0,s\0\0s\0\0\0"         //   its message
        "\0\0\0\x08/z\0\0,\0\0\0",             // the outer bundle's last element
        16 + 16 + 20 + 16 + 12);
  EXPECT_EQ(Hex(Written(w, buf)), Hex(want));
}

TEST(OscWriter, OverflowIsRefusedAtEveryCapacityBelowTheExactSize) {
  // The packets written at full size, then with every smaller buffer: never ok(), never
  // a write past the capacity (the guard bytes after it stay untouched), and at the exact
  // size the same bytes.
  for (auto write : {&WriteAllTypes, &WriteNested}) {
    uint8_t full[256];
    OscWriter f(full, sizeof full);
    write(f);
    const Bytes want = Written(f, full);
    for (std::size_t cap = 0; cap <= want.size(); ++cap) {
      uint8_t buf[300];
      std::memset(buf, 0xAA, sizeof buf);
      OscWriter w(buf, cap);
      write(w);
      for (std::size_t i = cap; i < sizeof buf; ++i)
        ASSERT_EQ(buf[i], 0xAA) << "wrote past capacity " << cap;
      if (cap < want.size()) {
        EXPECT_FALSE(w.ok()) << cap;
        EXPECT_FALSE(w.complete()) << cap;
        EXPECT_NE(std::string(w.error()).find("does not fit"), std::string::npos) << w.error();
      } else {
        EXPECT_EQ(Hex(Written(w, buf)), Hex(want));
      }
    }
  }
}

TEST(OscWriter, CallsOutOfOrderFailWithAReason) {
  uint8_t buf[256];
  auto error_of = [&buf](void (*calls)(OscWriter&)) {
    OscWriter w(buf, sizeof buf);
    calls(w);
    EXPECT_FALSE(w.complete());
    return std::string(w.ok() ? "" : w.error());
  };
  EXPECT_NE(error_of([](OscWriter& w) { w.Int32(1); }).find("outside a message"),
            std::string::npos);
  EXPECT_NE(error_of([](OscWriter& w) { w.EndBundle(); }).find("without BeginBundle"),
            std::string::npos);
  EXPECT_NE(error_of([](OscWriter& w) { w.EndMessage(); }).find("without BeginMessage"),
            std::string::npos);
  EXPECT_NE(error_of([](OscWriter& w) { w.BeginMessage("noslash"); }).find("'/'"),
            std::string::npos);
  EXPECT_NE(error_of([](OscWriter& w) {
              w.BeginMessage("/a");
              w.BeginMessage("/b");
            }).find("inside a message"),
            std::string::npos);
  EXPECT_NE(error_of([](OscWriter& w) {
              w.BeginMessage("/a");
              w.String(nullptr);
            }).find("null"),
            std::string::npos);
  EXPECT_NE(error_of([](OscWriter& w) {
              w.BeginMessage("/a");
              w.EndMessage();
              w.BeginMessage("/b");
            }).find("already complete"),
            std::string::npos);
  EXPECT_NE(error_of([](OscWriter& w) {
              for (int i = 0; i <= OscWriter::kMaxDepth; ++i) w.BeginBundle(1);
            }).find("nested too deep"),
            std::string::npos);
  // Unfinished is not complete, though nothing failed.
  OscWriter w(buf, sizeof buf);
  w.BeginBundle(1);
  EXPECT_TRUE(w.ok());
  EXPECT_FALSE(w.complete());
}

TEST(OscWriter, AllocatesNothing) {
  uint8_t buf[256];
  uint64_t allocations;
  std::size_t total = 0;
  {
    myoface::test::AllocCounter counter;
    for (int i = 0; i < 100; ++i) {
      OscWriter w(buf, sizeof buf);
      WriteNested(w);
      total += w.size();
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(total, 100u * 80u);
}

// ---- reader ----

std::string CheckError(const Bytes& b, int max_depth = 4) {
  const char* why = "";
  return CheckOscPacket(b.data(), b.size(), max_depth, &why) ? "" : why;
}

TEST(OscReader, ReadsBackWhatTheWriterWrote) {
  uint8_t buf[256];
  OscWriter w(buf, sizeof buf);
  WriteAllTypes(w);
  ASSERT_TRUE(w.complete());
  EXPECT_EQ(CheckError(Bytes(buf, buf + w.size())), "");
  OscMessage m;
  const char* why = "";
  ASSERT_TRUE(ParseOscMessage(buf, w.size(), &m, &why)) << why;
  EXPECT_STREQ(m.address, "/ab");
  EXPECT_STREQ(m.tags, "ifdssit");
  EXPECT_EQ(m.num_tags, 7u);
  OscArgReader it(m);
  int32_t i = 0;
  float f = 0;
  double d = 0;
  const char* s = nullptr;
  ASSERT_TRUE(it.Int32(&i));
  EXPECT_EQ(i, 0x01020304);
  ASSERT_TRUE(it.Float(&f));
  EXPECT_EQ(f, 1.0f);
  ASSERT_TRUE(it.Double(&d));
  EXPECT_EQ(d, 0.5);
  ASSERT_TRUE(it.String(&s));
  EXPECT_STREQ(s, "abc");
  ASSERT_TRUE(it.String(&s));
  EXPECT_STREQ(s, "wxyz");
  ASSERT_TRUE(it.Int32(&i));
  EXPECT_EQ(i, -2);
  EXPECT_EQ(it.remaining(), 1u);
  // The next one is a timetag, not an int: refused with a reason, and then stays failed.
  EXPECT_FALSE(it.Int32(&i));
  EXPECT_NE(std::string(it.error()).find("another type tag"), std::string::npos);
  EXPECT_FALSE(it.Float(&f));
}

TEST(OscReader, ReadingPastTheLastArgumentFails) {
  const Bytes b = B("/a\0\0,f\0\0\x3f\x80\0\0", 12);
  OscMessage m;
  const char* why = "";
  ASSERT_TRUE(ParseOscMessage(b.data(), b.size(), &m, &why)) << why;
  OscArgReader it(m);
  float f = 0;
  ASSERT_TRUE(it.Float(&f));
  EXPECT_FALSE(it.Float(&f));
  EXPECT_NE(std::string(it.error()).find("no OSC argument left"), std::string::npos);
}

TEST(OscReader, WalksBundleElementsAndTheTimetag) {
  uint8_t buf[256];
  OscWriter w(buf, sizeof buf);
  WriteNested(w);
  ASSERT_TRUE(w.complete());
  EXPECT_EQ(CheckError(Bytes(buf, buf + w.size())), "");
  OscBundleReader b;
  ASSERT_TRUE(b.Open(buf, w.size()));
  EXPECT_EQ(b.timetag(), 0x0000000100000002ull);
  const uint8_t* el = nullptr;
  std::size_t n = 0;
  std::vector<std::size_t> sizes;
  std::vector<bool> bundles;
  while (b.Next(&el, &n)) {
    sizes.push_back(n);
    bundles.push_back(IsOscBundle(el, n));
  }
  EXPECT_EQ(b.error(), nullptr);
  EXPECT_EQ(sizes, (std::vector<std::size_t>{12, 32, 8}));
  EXPECT_EQ(bundles, (std::vector<bool>{false, true, false}));
}

TEST(OscReader, MalformedMessagesAreRejectedWithAReason) {
  struct Case {
    Bytes bytes;
    const char* reason;
  };
  const Case cases[] = {
      {B("", 0), "empty"},
      {B("/ab", 3), "multiple of 4"},
      {B("xab\0", 4), "start with '/'"},
      {B("/abc", 4), "address has no NUL"},
      {B("/abcdef\0", 8), ""},  // valid: no type tags at all
      {B("/a\0\0ii\0\0", 8), "does not start with ','"},
      {B("/a\0\0,iii", 8), "type-tag string has no NUL"},
      {B("/a\0\0,x\0\0\0\0\0\0", 12), "unknown OSC type tag"},
      {B("/a\0\0,i\0\0", 8), "cut off"},
      {B("/a\0\0,d\0\0\0\0\0\0", 12), "cut off"},
      {B("/a\0\0,s\0\0abcd", 12), "string argument has no NUL"},
      {B("/a\0\0,b\0\0\xff\xff\xff\xfc", 12), "blob size is negative"},
      {B("/a\0\0,b\0\0\0\0\0\x05\0\0\0\0", 16), "longer than the message"},
      {B("/a\0\0,b\0\0\0\0\0\0", 12), ""},  // a zero-length blob is valid OSC
      {B("/a\0\0,b\0\0", 8), "blob size is cut off"},
      {B("/a\0\0,TFNI[]\0", 12), ""},  // argument-less tags
  };
  for (const Case& c : cases) {
    const std::string err = CheckError(c.bytes);
    if (c.reason[0] == '\0') {
      EXPECT_EQ(err, "") << Hex(c.bytes);
    } else {
      EXPECT_NE(err.find(c.reason), std::string::npos) << Hex(c.bytes) << ": got '" << err << "'";
    }
  }
}

Bytes BundleOf(std::initializer_list<Bytes> elements,
               std::initializer_list<uint32_t> size_words = {}) {
  Bytes b = B("#bundle\0\0\0\0\0\0\0\0\1", 16);
  auto sw = size_words.begin();
  for (const Bytes& e : elements) {
    const uint32_t n = sw != size_words.end() ? *sw++ : static_cast<uint32_t>(e.size());
    for (int i = 3; i >= 0; --i) b.push_back(static_cast<uint8_t>(n >> (8 * i)));
    b.insert(b.end(), e.begin(), e.end());
  }
  return b;
}

TEST(OscReader, MalformedBundlesAreRejectedWithAReason) {
  const Bytes msg = B("/a\0\0,\0\0\0", 8);
  EXPECT_EQ(CheckError(BundleOf({msg, msg})), "");
  EXPECT_EQ(CheckError(BundleOf({})), "");  // an empty bundle is valid framing
  EXPECT_NE(CheckError(B("#bundle\0\0\0\0\0", 12)).find("timetag is cut off"), std::string::npos);
  EXPECT_NE(CheckError(BundleOf({msg}, {0xfffffff8u})).find("negative"), std::string::npos);
  EXPECT_NE(CheckError(BundleOf({msg}, {6})).find("multiple of 4"), std::string::npos);
  EXPECT_NE(CheckError(BundleOf({msg}, {12})).find("longer than its bundle"), std::string::npos);
  EXPECT_NE(CheckError(BundleOf({Bytes{}})).find("empty OSC message"), std::string::npos);
  EXPECT_NE(CheckError(BundleOf({B("/a\0\0,q\0\0", 8)})).find("unknown OSC type tag"),
            std::string::npos);
  // Every truncation of a valid bundle that does not end on an element boundary fails.
  uint8_t buf[256];
  OscWriter w(buf, sizeof buf);
  WriteNested(w);
  ASSERT_TRUE(w.complete());
  const Bytes full(buf, buf + w.size());
  for (std::size_t n = 0; n < full.size(); ++n) {
    const bool boundary = n == 16 || n == 32 || n == 68;  // after each top-level element
    EXPECT_EQ(CheckError(Bytes(full.begin(), full.begin() + static_cast<long>(n))).empty(),
              boundary)
        << n;
  }
}

TEST(OscReader, NestingDeeperThanTheLimitIsRejected) {
  uint8_t buf[512];
  for (int depth = 1; depth <= OscWriter::kMaxDepth; ++depth) {
    OscWriter w(buf, sizeof buf);
    for (int i = 0; i < depth; ++i) w.BeginBundle(1);
    for (int i = 0; i < depth; ++i) w.EndBundle();
    ASSERT_TRUE(w.complete());
    const Bytes b(buf, buf + w.size());
    // max_depth counts the levels below the top bundle.
    EXPECT_EQ(CheckError(b, depth - 1), "") << depth;
    EXPECT_NE(CheckError(b, depth - 2).find("nested too deep"), std::string::npos) << depth;
  }
}

TEST(OscReader, NothingIsReadOutsideTheDatagram) {
  // Every prefix of a valid message copied into an exact-size heap block (ASan builds
  // catch a read past it); the reader must refuse all of them but the full one.
  const Bytes& full = kAllTypes;
  for (std::size_t n = 1; n <= full.size(); ++n) {
    std::vector<uint8_t> exact(full.begin(), full.begin() + static_cast<long>(n));
    const std::string err = CheckError(exact);
    EXPECT_EQ(err.empty(), n == full.size() || n == 4)
        << n << ": " << err;  // "/ab\0" alone is a message
  }
}

#if MYOFACE_TEST_WITH_OSCPACK
bool OscpackUsable() { return sizeof(osc::int32) == 4; }

TEST(OscCodecVsOscpack, WriterBytesEqualOscpacks) {
  if (!OscpackUsable())
    GTEST_SKIP() << "this oscpack build has an 8-byte osc::int32 (Debian arm64)";
  char obuf[256];
  osc::OutboundPacketStream p(obuf, sizeof obuf);
  p << osc::BeginBundle(osc::TimeTag(0x0000000100000002ull)) << osc::BeginMessage("/x") << 2.0f
    << osc::EndMessage << osc::BeginBundleImmediate << osc::BeginMessage("/yy") << "s"
    << osc::EndMessage << osc::EndBundle << osc::BeginMessage("/z") << osc::EndMessage
    << osc::EndBundle;
  uint8_t buf[256];
  OscWriter w(buf, sizeof buf);
  WriteNested(w);
  EXPECT_EQ(Hex(Written(w, buf)), Hex(Bytes(obuf, obuf + p.Size())));

  osc::OutboundPacketStream q(obuf, sizeof obuf);
  q << osc::BeginMessage("/ab") << osc::int32(0x01020304) << 1.0f << 0.5 << "abc"
    << "wxyz" << osc::int32(-2) << osc::TimeTag(0x0102030405060708ull) << osc::EndMessage;
  EXPECT_EQ(Hex(kAllTypes), Hex(Bytes(obuf, obuf + q.Size())));
}

TEST(OscCodecVsOscpack, OscpackParsesWhatTheWriterWrote) {
  if (!OscpackUsable())
    GTEST_SKIP() << "this oscpack build has an 8-byte osc::int32 (Debian arm64)";
  uint8_t buf[256];
  OscWriter w(buf, sizeof buf);
  WriteAllTypes(w);
  ASSERT_TRUE(w.complete());
  osc::ReceivedPacket packet(reinterpret_cast<const char*>(buf),
                             static_cast<osc::osc_bundle_element_size_t>(w.size()));
  ASSERT_FALSE(packet.IsBundle());
  osc::ReceivedMessage m(packet);
  EXPECT_STREQ(m.AddressPattern(), "/ab");
  auto it = m.ArgumentsBegin();
  EXPECT_EQ((it++)->AsInt32(), 0x01020304);
  EXPECT_EQ((it++)->AsFloat(), 1.0f);
  EXPECT_EQ((it++)->AsDouble(), 0.5);
  EXPECT_STREQ((it++)->AsString(), "abc");
  EXPECT_STREQ((it++)->AsString(), "wxyz");
  EXPECT_EQ((it++)->AsInt32(), -2);
  EXPECT_EQ((it++)->AsTimeTag(), 0x0102030405060708ull);
  EXPECT_TRUE(it == m.ArgumentsEnd());
}
#endif

}  // namespace
}  // namespace myoface::sinks
