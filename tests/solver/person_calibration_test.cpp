// PersonCalibration text: round trip and the parser's bounds checks.
#include "myoface/solver/person_calibration.h"

#include <memory>
#include <string>

#include <gtest/gtest.h>

namespace myoface {
namespace {

std::unique_ptr<PersonCalibration> Sample() {
  auto c = std::make_unique<PersonCalibration>();
  c->num_points = 3;
  c->num_muscles = 2;
  c->has_neutral = true;
  c->neutral_frames = 30;
  const float o[9] = {0.5f, -1.25f, 0.0f, 1e-7f, 3.0f, -2.0f, 0.1f, 0.2f, 0.3f};
  for (int i = 0; i < 9; ++i) c->neutral_offset[i] = o[i];
  c->has_gains = true;
  c->gain[0] = 1.5f;
  c->gain[1] = 0.75f;
  return c;
}

Status ParseString(const std::string& s, PersonCalibration* out) {
  return ParseCalibration(s.data(), s.size(), out);
}

TEST(PersonCalibration, RoundTripsExactly) {
  auto in = Sample();
  std::string buf(kMaxCalibrationTextBytes, '\0');
  size_t len = 0;
  ASSERT_TRUE(SerializeCalibration(*in, buf.data(), buf.size(), &len).ok());
  const std::string text = buf.substr(0, len);
  EXPECT_EQ(text.rfind("myoface-calibration 1\npoints 3\nmuscles 2\nneutral_frames 30\n", 0), 0u)
      << text;
  auto out = std::make_unique<PersonCalibration>();
  const Status s = ParseString(text, out.get());
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(out->num_points, 3);
  EXPECT_EQ(out->num_muscles, 2);
  EXPECT_TRUE(out->has_neutral);
  EXPECT_TRUE(out->has_gains);
  EXPECT_EQ(out->neutral_frames, 30);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(out->neutral_offset[i], in->neutral_offset[i]) << i;
  EXPECT_EQ(out->gain[0], 1.5f);
  EXPECT_EQ(out->gain[1], 0.75f);
}

TEST(PersonCalibration, FullSizeCalibrationFitsTheDocumentedBuffer) {
  auto c = std::make_unique<PersonCalibration>();
  c->num_points = kMaxLandmarks;
  c->num_muscles = kMaxMuscles;
  c->has_neutral = c->has_gains = true;
  c->neutral_frames = 1000000;
  for (int i = 0; i < 3 * kMaxLandmarks; ++i) c->neutral_offset[i] = -1.23456789e-30f;
  for (int m = 0; m < kMaxMuscles; ++m) c->gain[m] = 1.23456789e30f;
  std::string buf(kMaxCalibrationTextBytes, '\0');
  size_t len = 0;
  EXPECT_TRUE(SerializeCalibration(*c, buf.data(), buf.size(), &len).ok());
  // ... and a too-small buffer is an error, not a truncation.
  EXPECT_FALSE(SerializeCalibration(*c, buf.data(), 100, &len).ok());
}

TEST(PersonCalibration, WithoutGainsParsesAsUnitGains) {
  auto out = std::make_unique<PersonCalibration>();
  ASSERT_TRUE(
      ParseString(
          "myoface-calibration 1\npoints 1\nmuscles 2\nneutral_frames 2\noffset 0 1 2 3\nend\n",
          out.get())
          .ok());
  EXPECT_FALSE(out->has_gains);
  EXPECT_EQ(out->gain[0], 1.0f);
  EXPECT_EQ(out->gain[1], 1.0f);
  EXPECT_EQ(out->neutral_offset[2], 3.0f);
}

struct BadCase {
  const char* text;
  const char* expect_in_message;
};

TEST(PersonCalibration, RejectsMalformedTextNamingLineAndField) {
  const BadCase cases[] = {
      {"", "missing header"},
      {"calibration 1\n", "line 1: expected header"},
      {"myoface-calibration 2\n", "line 1: expected header"},
      {"myoface-calibration 1\npoints 999\n", "line 2: points '999'"},
      {"myoface-calibration 1\npoints 2\nmuscles 1\nneutral_frames 1\noffset 2 0 0 0\n",
       "line 5: offset index '2'"},
      {"myoface-calibration 1\npoints 1\nmuscles 1\nneutral_frames 1\noffset 0 nan 0 0\n",
       "offset 0 value 'nan'"},
      {"myoface-calibration 1\npoints 1\nmuscles 1\nneutral_frames 1\noffset 0 1 1\n",
       "wrong field count"},
      {"myoface-calibration 1\npoints 1\nmuscles 1\nneutral_frames 1\noffset 0 0 0 0\noffset 0 0 0 "
       "0\n",
       "offset 0 repeated"},
      {"myoface-calibration 1\npoints 1\nmuscles 1\ngain 0 -2\nend\n", "gain 0 value '-2'"},
      {"myoface-calibration 1\npoints 1\nmuscles 2\ngain 0 2\nend\n", "1 gain lines for 2 muscles"},
      {"myoface-calibration 1\npoints 2\nmuscles 1\nneutral_frames 1\noffset 0 0 0 0\nend\n",
       "1 offset lines for 2 points"},
      {"myoface-calibration 1\npoints 1\nmuscles 1\n", "missing 'end'"},
      {"myoface-calibration 1\npoints 1\nmuscles 1\nfrobnicate 3\n", "unknown record 'frobnicate'"},
      {"myoface-calibration 1\npoints 1x\n", "points '1x'"},
  };
  for (const BadCase& c : cases) {
    auto out = std::make_unique<PersonCalibration>();
    const Status s = ParseString(c.text, out.get());
    EXPECT_FALSE(s.ok()) << c.text;
    EXPECT_NE(std::string(s.message()).find(c.expect_in_message), std::string::npos)
        << "text: " << c.text << "\nmessage: " << s.message();
  }
}

TEST(PersonCalibration, LongLineIsAnErrorNotAnOverflow) {
  std::string text = "myoface-calibration 1\n" + std::string(5000, 'x') + "\n";
  auto out = std::make_unique<PersonCalibration>();
  const Status s = ParseString(text, out.get());
  EXPECT_FALSE(s.ok());
  EXPECT_NE(std::string(s.message()).find("line 2: longer than"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace myoface
