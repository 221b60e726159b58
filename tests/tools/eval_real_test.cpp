// `myoface eval-real` on the development set of real posed expressions (68-point
// landmarks of five people, read from ../shared beside the repository; skipped without
// it). The floors sit a little below what the command measured on 2026-12-22 (docs/solver.md,
// "Real faces"); every neutral there is leave-one-photo-out and the expression reading is
// re-fitted leave-one-person-out. Also: with the prototype fit, the identity modes make more
// of a stranger's neutral photos read neutral; the fitted reading beats the prototype fit.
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
#if defined(MYOFACE_TEST_EMULATED) || defined(MYOFACE_TEST_SANITIZED)
  // The whole leave-one-person-out evaluation, with its nested model choice, takes ~8 s
  // natively, ~10 min under ASan + UBSan and over 15 min under qemu; the same code's
  // figures are asserted natively, and the sanitizers still run eval-real end to end in
  // the tests below.
  GTEST_SKIP() << "the full real-face evaluation is asserted natively (too slow here)";
#endif
  const CliRun r = Myoface("eval-real '" + kData.string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Json j = Json::parse(r.output);
  EXPECT_EQ(j["photos"], 108);
  EXPECT_EQ(j["subjects"], 5);
  const Json single = Mode(j, "single"), automatic = Mode(j, "automatic"),
             calibrated = Mode(j, "calibrated");
  EXPECT_EQ(j["reading"], "fitted, leave-one-person-out");
  // Measured: single 54.6 %, automatic 57.4 % (LDA), calibrated 70.4 % (either model,
  // chosen nested: logistic in every fold; LDA alone 64.8 %); chance 14 %. The calibrated
  // bound is the target.
  EXPECT_GE(single["top1"].get<double>(), 0.50);
  EXPECT_GE(automatic["top1"].get<double>(), 0.52);
  EXPECT_GE(calibrated["top1"].get<double>(), 0.70);
  EXPECT_EQ(j["reading_model"]["single"], "lda");
  EXPECT_EQ(j["reading_model"]["calibrated"], "any");
  // Neutral photos read neutral: single 80 %, automatic 87 %, calibrated 93 %.
  EXPECT_GE(single["neutral_read_neutral"].get<double>(), 0.73);
  EXPECT_GE(automatic["neutral_read_neutral"].get<double>(), 0.8);
  EXPECT_GE(calibrated["neutral_read_neutral"].get<double>(), 0.86);
  // The weights are the posteriors at the temperature fitted on the training people
  // (softest meeting 0.8 per person for neutral, 0.5 for the expressions there): neither
  // 0/1 nor flat. Measured, calibrated, median weight over the photos read right: neutral
  // 0.88, the expressions 0.62-1.00 (fear lowest); at temperature 1 (--no-temperature) the
  // logistic fit gave 0.36-0.96, LDA 0.91-1.00.
  // The target for a neutral face, on the held-out people: the median neutral
  // weight of the 15 neutral photos, measured 0.83 / 0.97 / 0.88.
  for (const Json* m : {&single, &automatic, &calibrated}) {
    EXPECT_GE((*m)["median_label_weight"]["neutral"].get<double>(), 0.8) << (*m)["mode"];
  }
  const Json& right = calibrated["median_weight_read_right"];
  EXPECT_GE(right["neutral"].get<double>(), 0.7);
  EXPECT_LE(right["neutral"].get<double>(), 0.95);
  for (const char* e : {"happiness", "sadness", "surprise", "anger", "disgust", "fear"}) {
    EXPECT_GE(right[e].get<double>(), 0.4) << e;
  }
  // With the person's neutral, anger's corrugator fires on most anger photos and the
  // levator labii superioris alaeque nasi is no longer silent on disgust.
  const Json& anger = calibrated["firing"]["anger"];
  EXPECT_GE(anger["corrugator_L"]["fires"].get<double>(), 0.8);
  const Json& disgust = calibrated["firing"]["disgust"];
  EXPECT_GT(disgust["levator_labii_superioris_alaeque_nasi_L"]["mean"].get<double>() +
                disgust["levator_labii_superioris_alaeque_nasi_R"]["mean"].get<double>(),
            0.0);
  // With the expression-informed prior (the reading re-fitted without the person), the
  // prototype muscles the plain prior silenced fire on half the photos of their
  // expression: happiness's orbicularis oculi and surprise's frontalis.
  const Json& happiness = calibrated["firing"]["happiness"];
  const Json& surprise = calibrated["firing"]["surprise"];
  for (const char* side : {"_L", "_R"}) {
    const std::string s(side);
    EXPECT_GE(happiness["orbicularis_oculi_orbital" + s]["fires"].get<double>(), 0.5) << s;
    EXPECT_GE(surprise["frontalis_medial" + s]["fires"].get<double>(), 0.5) << s;
    EXPECT_GE(surprise["frontalis_lateral" + s]["fires"].get<double>(), 0.5) << s;
  }
}

TEST(EvalReal, TheExpressionInformedPriorFiresMusclesThePlainPriorSilences) {
  if (!fs::exists(kData / "labels.csv")) GTEST_SKIP() << "no development data at " << kData;
#if defined(MYOFACE_TEST_EMULATED) || defined(MYOFACE_TEST_SANITIZED)
  // Two calibrated leave-one-person-out evaluations: ~20 s natively, many minutes under
  // ASan + UBSan or qemu (see DevelopmentSetReadsAboveTheMeasuredFloors).
  GTEST_SKIP() << "the real-face evaluation is asserted natively (too slow here)";
#endif
  // The same photos, calibrated, with the plain prior (expression_prior 1) and the
  // default: the reading (of the plain solve) and so top-1 are the same; orbicularis oculi
  // fires on happiness photos far more often, and no prototype muscle of any expression
  // fires less often on its photos by more than one photo in fifteen.
  auto run = [](const std::string& extra) {
    const CliRun r =
        Myoface("eval-real '" + kData.string() + "' --json --modes calibrated" + extra);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return Mode(Json::parse(r.output), "calibrated");
  };
  const Json plain = run(" --expression-prior 1");
  const Json informed = run("");
  EXPECT_EQ(plain["top1"], informed["top1"]);
  EXPECT_EQ(plain["confusion"], informed["confusion"]);
  const double before =
      plain["firing"]["happiness"]["orbicularis_oculi_orbital_L"]["fires"].get<double>();
  const double after =
      informed["firing"]["happiness"]["orbicularis_oculi_orbital_L"]["fires"].get<double>();
  EXPECT_GT(after, before + 0.3) << "plain " << before << ", informed " << after;
  for (auto& [expression, muscles] : plain["firing"].items()) {
    for (auto& [muscle, f] : muscles.items()) {
      EXPECT_GE(informed["firing"][expression][muscle]["fires"].get<double>(),
                f["fires"].get<double>() - 0.07)
          << expression << " " << muscle;
    }
  }
}

TEST(EvalReal, FittedReadingBeatsThePrototypeFit) {
  if (!fs::exists(kData / "labels.csv")) GTEST_SKIP() << "no development data at " << kData;
#if defined(MYOFACE_TEST_EMULATED) || defined(MYOFACE_TEST_SANITIZED)
  // The whole leave-one-person-out evaluation, with its nested model choice, takes ~8 s
  // natively, ~10 min under ASan + UBSan and over 15 min under qemu; the same code's
  // figures are asserted natively, and the sanitizers still run eval-real end to end in
  // the tests below.
  GTEST_SKIP() << "the full real-face evaluation is asserted natively (too slow here)";
#endif
  const CliRun fitted = Myoface("eval-real '" + kData.string() + "' --json --modes calibrated");
  const CliRun prototypes =
      Myoface("eval-real '" + kData.string() + "' --json --modes calibrated --reading prototypes");
  ASSERT_EQ(fitted.exit_code, 0) << fitted.output;
  ASSERT_EQ(prototypes.exit_code, 0) << prototypes.output;
  // Measured: 64.8 % against 38.0 %.
  const double a = Mode(Json::parse(fitted.output), "calibrated")["top1"];
  const double b = Mode(Json::parse(prototypes.output), "calibrated")["top1"];
  EXPECT_GT(a, b + 0.15) << "fitted " << a << ", prototypes " << b;
}

// The fitted reading measures from the rig's own neutral without the identity modes'
// shape, so the modes show in the prototype fit (53 % against 33 % measured).
TEST(EvalReal, IdentityModesMakeStrangersNeutralPhotosReadNeutral) {
  if (!fs::exists(kData / "labels.csv")) GTEST_SKIP() << "no development data at " << kData;
  const CliRun with =
      Myoface("eval-real '" + kData.string() + "' --json --modes single --reading prototypes");
  const CliRun without = Myoface("eval-real '" + kData.string() +
                                 "' --json --modes single --no-identity --reading prototypes");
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

TEST(EvalReal, FitIntensityWithTheFittedReadingIsAUsageError) {
  const CliRun r = Myoface("eval-real . --fit-intensity");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--reading prototypes"), std::string::npos) << r.output;
}

}  // namespace
