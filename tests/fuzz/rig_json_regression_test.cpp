// Regression tests for the rig JSON bugs fuzz_rig_json found. nlohmann::json throws
// out_of_range (not parse_error) for a number that overflows a double, and
// ParseRigJson only caught parse_error, so `1e400` in a rig file reached std::terminate.
// The input itself is corpus/rig_json/regression_number_overflow.json.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "myoface/rigc/rig_json.h"
#include "myoface/runtime/arena.h"
#include "myoface/runtime/rig_compiler.h"
#include "myoface/runtime/rig_loader.h"

namespace myoface::rigc {
namespace {

TEST(RigJsonRegression, NumberOverflowIsAParseErrorNamingTheFile) {
  RigSource source;
  const Status st =
      ParseRigJson(R"({"format": "myoface-rig", "version": 1e400})", "overflow.json", &source);
  EXPECT_EQ(st.code(), StatusCode::kParseError) << st.message();
  EXPECT_NE(std::strstr(st.message(), "overflow.json"), nullptr) << st.message();
}

// corpus/rig_json/regression_compiled_rig_loads.json: a rotation whose vertex group is
// empty. ParseRigJson and CompileRig accepted it (the group was named) and LoadRig refused
// the blob (an empty group compiles to none), which fuzz_rig_json reports as a crash. The
// source is now refused, naming the muscle and its empty group; a source that passes must
// still compile and load, which the fuzzer checks on every input it accepts.
TEST(RigJsonRegression, ARotationWithAnEmptyGroupIsRefusedAtTheSource) {
  std::ifstream in(MYOFACE_FUZZ_CORPUS_DIR "/rig_json/regression_compiled_rig_loads.json");
  ASSERT_TRUE(in.good());
  std::stringstream text;
  text << in.rdbuf();
  RigSource source;
  const Status parsed = ParseRigJson(text.str(), "regression.json", &source);
  ASSERT_FALSE(parsed.ok());
  EXPECT_NE(std::strstr(parsed.message(), "jaw_rotation"), nullptr) << parsed.message();
  EXPECT_NE(std::strstr(parsed.message(), "\"jaw\" has no vertices"), nullptr) << parsed.message();

  // With one member in the group, the same rig passes, compiles and loads.
  const std::string fixed_text = [&] {
    std::string t = text.str();
    const std::string empty = "\"jaw\": []";
    const size_t at = t.find(empty);
    EXPECT_NE(at, std::string::npos);
    if (at != std::string::npos) t.replace(at, empty.size(), "\"jaw\": [[5, 1]]");
    return t;
  }();
  RigSource fixed;
  const Status reparsed = ParseRigJson(fixed_text, "regression.json", &fixed);
  ASSERT_TRUE(reparsed.ok()) << reparsed.message();
  std::vector<uint8_t> blob;
  const Status compiled = CompileRig(fixed, &blob);
  ASSERT_TRUE(compiled.ok()) << compiled.message();
  std::size_t bytes = 0;
  const Status sized = RigArenaBytes(blob.data(), blob.size(), &bytes);
  ASSERT_TRUE(sized.ok()) << sized.message();
  std::vector<unsigned char> buffer(bytes);
  Arena arena(buffer.data(), buffer.size());
  const Rig* rig = nullptr;
  const Status loaded = LoadRig(blob.data(), blob.size(), &arena, &rig);
  EXPECT_TRUE(loaded.ok()) << loaded.message();
}

}  // namespace
}  // namespace myoface::rigc
