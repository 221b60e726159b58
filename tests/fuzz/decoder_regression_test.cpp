// Regression tests for the decoder bugs the fuzzers found (the inputs themselves are in
// corpus/<target>/regression_*.bin and replayed by fuzz_replay_<target>):
//  - oscpack returned a null type-tag string for a message whose tag string is empty or
//    absent; the VMC and myoface decoders passed it to strcmp (crash).
//  - oscpack's bundle walker looped forever on a negative element size; a single crafted
//    datagram hung `myoface receive` (the test has a CTest timeout so a hang fails).
// The decoders now parse with our own OSC reader (platform/sinks/osc_reader.h) instead of
// oscpack; these stay as regressions of the reader.
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "myoface/platform/sinks/myoface_decoder.h"
#include "myoface/platform/sinks/vmc_decoder.h"

namespace myoface::sinks {
namespace {

std::vector<uint8_t> Bytes(const char* s, std::size_t n) {
  std::vector<uint8_t> v;
  for (std::size_t i = 0; i < n; ++i) v.push_back(static_cast<uint8_t>(s[i]));
  return v;
}

// Appends with push_back (GCC 12 warns falsely on vector::insert of small arrays).
void Append(std::vector<uint8_t>* v, const uint8_t* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) v->push_back(p[i]);
}

// "/VMC/Ext/T" padded to 12 bytes, then an empty type tag string "," padded to 4.
const std::vector<uint8_t> kEmptyTags = Bytes("/VMC/Ext/T\0\0,\0\0\0", 16);
// The same address with no type tag string at all (allowed by old OSC senders).
const std::vector<uint8_t> kNoTags = Bytes("/VMC/Ext/T\0\0", 12);

// A bundle whose one element claims -4 bytes (0xFFFFFFFC), followed by a few bytes.
std::vector<uint8_t> NegativeElementBundle() {
  std::vector<uint8_t> b = Bytes("#bundle\0\0\0\0\0\0\0\0\1", 16);
  const uint8_t size[4] = {0xFF, 0xFF, 0xFF, 0xFC};
  Append(&b, size, 4);
  for (int i = 0; i < 8; ++i) b.push_back(0);
  return b;
}

TEST(DecoderRegression, VmcMessageWithEmptyTypeTagsIsAParseError) {
  auto d = std::make_unique<VmcDatagram>();
  const Status st = DecodeVmc(kEmptyTags.data(), kEmptyTags.size(), d.get());
  EXPECT_EQ(st.code(), StatusCode::kParseError) << st.message();
  EXPECT_FALSE(d->has_time);
}

TEST(DecoderRegression, VmcMessageWithoutTypeTagsIsAParseError) {
  auto d = std::make_unique<VmcDatagram>();
  const Status st = DecodeVmc(kNoTags.data(), kNoTags.size(), d.get());
  EXPECT_EQ(st.code(), StatusCode::kParseError) << st.message();
}

TEST(DecoderRegression, VmcBundleWithNegativeElementSizeIsRejected) {
  const std::vector<uint8_t> b = NegativeElementBundle();
  auto d = std::make_unique<VmcDatagram>();
  const Status st = DecodeVmc(b.data(), b.size(), d.get());
  EXPECT_EQ(st.code(), StatusCode::kParseError) << st.message();
}

TEST(DecoderRegression, MyofaceBundleWithNegativeElementSizeIsRejected) {
  const std::vector<uint8_t> b = NegativeElementBundle();
  MyofaceDecoder decoder;
  auto d = std::make_unique<MyofaceDatagram>();
  const Status st = decoder.Decode(b.data(), b.size(), d.get());
  EXPECT_EQ(st.code(), StatusCode::kParseError) << st.message();
}

TEST(DecoderRegression, MyofaceBundleWithEmptyTypeTagsIsAParseError) {
  // A bundle holding one message "/myoface/frame" with an empty tag string.
  std::vector<uint8_t> b = Bytes("#bundle\0\0\0\0\0\0\0\0\1", 16);
  const std::vector<uint8_t> msg = Bytes("/myoface/frame\0\0,\0\0\0", 20);
  const uint8_t size[4] = {0, 0, 0, static_cast<uint8_t>(msg.size())};
  Append(&b, size, 4);
  Append(&b, msg.data(), msg.size());
  MyofaceDecoder decoder;
  auto d = std::make_unique<MyofaceDatagram>();
  const Status st = decoder.Decode(b.data(), b.size(), d.get());
  EXPECT_EQ(st.code(), StatusCode::kParseError) << st.message();
}

}  // namespace
}  // namespace myoface::sinks
