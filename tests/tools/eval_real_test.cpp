// `myoface eval-real` on the development set of real posed expressions (68-point
// landmarks of five people, read from ../shared beside the repository; skipped without
// it). The floors sit a little below what the command measured on 2026-12-17 (docs/solver.md,
// "Real faces"); every neutral there is leave-one-photo-out, no parameter was fitted on the
// photos. Also: the identity modes make more of a stranger's neutral photos read neutral.
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

// MYOFACE_REAL_EXPRESSIONS overrides the place (a worktree has no ../shared beside it).
const fs::path kData =
    std::getenv("MYOFACE_REAL_EXPRESSIONS")
        ? fs::path(std::getenv("MYOFACE_REAL_EXPRESSIONS"))
        : fs::path(MYOFACE_SOURCE_DIR) / ".." / "shared" / "data" / "real-expressions";

struct CliRun {
  int exit_code = -1;
  std::string output;
};

CliRun Myoface(const std::string& args) {
  const std::string cmd = std::string("'") + MYOFACE_CLI + "' " + args + " 2>&1";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n = 0;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) r.output.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

Json Mode(const Json& j, const std::string& name) {
  for (const Json& m : j["modes"]) {
    if (m["mode"] == name) return m;
  }
  ADD_FAILURE() << "no mode " << name;
  return Json::object();
}

TEST(EvalReal, DevelopmentSetReadsAboveTheMeasuredFloors) {
  if (!fs::exists(kData / "labels.csv")) GTEST_SKIP() << "no development data at " << kData;
  const CliRun r = Myoface("eval-real '" + kData.string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Json j = Json::parse(r.output);
  EXPECT_EQ(j["photos"], 108);
  EXPECT_EQ(j["subjects"], 5);
  const Json single = Mode(j, "single"), automatic = Mode(j, "automatic"),
             calibrated = Mode(j, "calibrated");
  // Measured: single 32.4 %, automatic 41.7 %, calibrated 38.0 % (chance 14 %).
  EXPECT_GE(single["top1"].get<double>(), 0.28);
  EXPECT_GE(automatic["top1"].get<double>(), 0.37);
  EXPECT_GE(calibrated["top1"].get<double>(), 0.33);
  // Neutral photos read neutral: single 53 %, automatic 80 %, calibrated 100 %.
  EXPECT_GE(single["neutral_read_neutral"].get<double>(), 0.45);
  EXPECT_GE(automatic["neutral_read_neutral"].get<double>(), 0.7);
  EXPECT_GE(calibrated["neutral_read_neutral"].get<double>(), 0.9);
  // With the person's neutral, anger's corrugator fires on most anger photos and the
  // levator labii superioris alaeque nasi is no longer silent on disgust.
  const Json& anger = calibrated["firing"]["anger"];
  EXPECT_GE(anger["corrugator_L"]["fires"].get<double>(), 0.8);
  const Json& disgust = calibrated["firing"]["disgust"];
  EXPECT_GT(disgust["levator_labii_superioris_alaeque_nasi_L"]["mean"].get<double>() +
                disgust["levator_labii_superioris_alaeque_nasi_R"]["mean"].get<double>(),
            0.0);
}

TEST(EvalReal, IdentityModesMakeStrangersNeutralPhotosReadNeutral) {
  if (!fs::exists(kData / "labels.csv")) GTEST_SKIP() << "no development data at " << kData;
  const CliRun with = Myoface("eval-real '" + kData.string() + "' --json --modes single");
  const CliRun without =
      Myoface("eval-real '" + kData.string() + "' --json --modes single --no-identity");
  ASSERT_EQ(with.exit_code, 0) << with.output;
  ASSERT_EQ(without.exit_code, 0) << without.output;
  const double a = Mode(Json::parse(with.output), "single")["neutral_read_neutral"];
  const double b = Mode(Json::parse(without.output), "single")["neutral_read_neutral"];
  EXPECT_GT(a, b + 0.1) << "with identity " << a << ", without " << b;
}

TEST(EvalReal, MissingLabelsFileIsAnErrorNamingIt) {
  const fs::path dir = fs::temp_directory_path() / "myoface_eval_real_empty";
  fs::create_directories(dir);
  const CliRun r = Myoface("eval-real '" + dir.string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("labels.csv"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

}  // namespace
