// The option schema walked row by row, against the built `myoface` executable and the
// TOML reader: every option is accepted by both front ends at a value of its own, rejected
// by both out of its range (naming its key), printed back by --check-config, overridden
// by the command line over the file, and its default is the library struct's.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "myoface/platform/http/live_page_server.h"
#include "myoface/platform/input/dlib_landmark_detector.h"
#include "myoface/platform/input/frame_source_factory.h"
#include "myoface/platform/sinks/retarget.h"
#include "myoface/solver/contraction_solver.h"
#include "myoface/solver/solver_config.h"
#include "run_option_schema.h"
#include "run_options.h"
#include "sink_test_util.h"

namespace myoface::run {
namespace {

namespace st = myoface::sinks::test;

struct Result {
  int status = -1;
  std::string out;  // stdout and stderr
};

Result Cli(const std::vector<std::string>& args) {
  st::Child child;
  std::vector<std::string> argv = {MYOFACE_CLI};
  argv.insert(argv.end(), args.begin(), args.end());
  Result r;
  if (!child.Start(argv)) return r;
  for (const auto& l : child.ReadLines(100000, 60.0)) r.out += l + "\n";
  r.status = child.Wait(60.0);
  r.out += child.err();
  return r;
}

std::vector<const OptionSpec*> Specs() {
  std::size_t n = 0;
  const OptionSpec* s = RunOptionSchema(&n);
  std::vector<const OptionSpec*> v;
  for (std::size_t i = 0; i < n; ++i) v.push_back(&s[i]);
  return v;
}

bool Numeric(const OptionSpec& s) {
  return s.kind == OptionKind::kInt || s.kind == OptionKind::kLong ||
         s.kind == OptionKind::kFloat || s.kind == OptionKind::kDouble;
}

// A value inside the range that is not the default (so setting it is visible).
std::string InRangeValue(const OptionSpec& s) {
  const double v = s.lo + (s.hi - s.lo) / 3.0;
  const bool integral = s.kind == OptionKind::kInt || s.kind == OptionKind::kLong;
  char buf[64];
  if (integral) {
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(std::ceil(v)));
  } else {
    std::snprintf(buf, sizeof buf, "%g", v);
  }
  return buf;
}

// What an option needs beside it to do anything (ValidateRunOptions refuses it alone):
// the command-line arguments and the TOML lines of the same section.
struct Companion {
  std::vector<std::string> cli;
  std::string toml;
};
Companion CompanionOf(const OptionSpec& s) {
  if (std::string(s.key) == "run.rt_priority") return {{"--threads", "2"}, "threads = 2\n"};
  return {};
}

std::string TomlFor(const OptionSpec& s, const std::string& value) {
  const std::string key = s.key;
  const std::size_t dot = key.find('.');
  std::string v = value;
  if (s.kind == OptionKind::kString || s.kind == OptionKind::kChoice) v = "\"" + value + "\"";
  if ((s.kind == OptionKind::kFloat || s.kind == OptionKind::kDouble) &&
      v.find_first_of(".e") == std::string::npos)
    v += ".0";
  return "[" + key.substr(0, dot) + "]\n" + key.substr(dot + 1) + " = " + v + "\n" +
         CompanionOf(s).toml;
}

std::string WriteToml(const std::string& text) {
  static int n = 0;
  const std::string path = st::TempDir() + "/schema_" + std::to_string(n++) + ".toml";
  std::ofstream(path) << text;
  return path;
}

// A landmark file as the input, so --check-config needs no camera.
const std::vector<std::string> kInput = {"--landmarks", "x.csv"};

TEST(RunOptionSchema, EveryRowIsComplete) {
  std::set<std::string> clis, keys;
  for (const OptionSpec* s : Specs()) {
    ASSERT_NE(s->key, nullptr);
    ASSERT_NE(s->cli, nullptr) << s->key;
    EXPECT_TRUE(keys.insert(s->key).second) << "key twice: " << s->key;
    EXPECT_TRUE(clis.insert(PrimaryCliName(*s)).second) << "option twice: " << s->cli;
    EXPECT_GT(std::string(s->help).size(), 5u) << s->key;
    if (Numeric(*s)) {
      EXPECT_LT(s->lo, s->hi) << s->key;
    }
    if (s->kind == OptionKind::kChoice) {
      ASSERT_NE(s->choices, nullptr) << s->key;
      EXPECT_NE(s->get_choice, nullptr);
      EXPECT_NE(s->set_choice, nullptr);
    } else {
      EXPECT_NE(s->field, nullptr) << s->key;
    }
    // The range check accepts the default.
    const RunOptions defaults;
    EXPECT_TRUE(CheckOptionRange(*s, defaults).ok()) << CheckOptionRange(*s, defaults).message();
  }
}

// The choices are the names the libraries themselves parse and print, in enum order.
TEST(RunOptionSchema, ChoiceNamesAreTheLibrariesOwn) {
  for (const OptionSpec* s : Specs()) {
    if (s->kind != OptionKind::kChoice) continue;
    for (int i = 0; s->choices[i] != nullptr; ++i) {
      RunOptions o;
      s->set_choice(o, i);
      const std::string key = s->key;
      if (key == "solver.method") {
        EXPECT_STREQ(SolverMethodName(o.method), s->choices[i]);
      } else if (key == "stream.vmc_names") {
        EXPECT_STREQ(sinks::VmcNamesName(o.vmc_names), s->choices[i]);
      } else if (key == "run.on_source_loss") {
        EXPECT_EQ(static_cast<int>(o.on_source_loss), i);
      } else {
        ADD_FAILURE() << "a choice this test does not know: " << key;
      }
      EXPECT_EQ(FormatOption(*s, o), s->choices[i]);
    }
  }
}

// `myoface run` and the library say the same thing about the same setting.
TEST(RunOptionSchema, DefaultsAreTheLibraryStructs) {
  const RunOptions o;
  const SolverConfig sc;
  EXPECT_EQ(o.smoothing, sc.smoothing.enabled);
  EXPECT_EQ(o.min_cutoff, sc.smoothing.min_cutoff_hz);
  EXPECT_EQ(o.beta, sc.smoothing.beta);
  EXPECT_EQ(o.hold_seconds, sc.hold_time_s);
  EXPECT_EQ(o.method, sc.method);
  const http::LivePageOptions po;
  EXPECT_EQ(o.http_fps, po.max_fps);
  EXPECT_EQ(o.http_max_clients, po.max_clients);
  EXPECT_EQ(o.http_allow_remote, po.allow_remote);
  const platform::FrameSourceOptions fo;
  EXPECT_EQ(o.camera_width, fo.width);
  EXPECT_EQ(o.camera_height, fo.height);
  EXPECT_EQ(o.camera_fps, fo.fps);
  EXPECT_EQ(o.max_width, fo.max_width);
  EXPECT_EQ(o.max_height, fo.max_height);
  const platform::DlibDetectorOptions dopt;
  EXPECT_EQ(o.redetect_every, dopt.redetect_every);
}

// Without options, --check-config prints every key at its default.
TEST(RunOptionSchema, CheckConfigPrintsEveryKeyAtItsDefault) {
  std::vector<std::string> args = {"run", "--check-config"};
  args.insert(args.end(), kInput.begin(), kInput.end());
  const Result r = Cli(args);
  ASSERT_EQ(r.status, 0) << r.out;
  const RunOptions defaults;
  for (const OptionSpec* s : Specs()) {
    const std::string line =
        std::string("  ") + s->key + " = " + FormatOption(*s, defaults) + "  (";
    if (std::string(s->key) == "input.landmarks") continue;  // given above
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
  }
}

// Each numeric option: a value inside its range is taken by both front ends and printed
// back; one past either end is refused by both, naming the key.
TEST(RunOptionSchema, NumbersInRangeAreTakenAndOutOfRangeRefusedByBoth) {
  for (const OptionSpec* s : Specs()) {
    if (!Numeric(*s)) continue;
    const std::string cli = PrimaryCliName(*s), key = s->key;
    const std::string good = InRangeValue(*s);
    const Companion with = CompanionOf(*s);
    std::vector<std::string> args = {"run", "--check-config", cli, good};
    args.insert(args.end(), with.cli.begin(), with.cli.end());
    args.insert(args.end(), kInput.begin(), kInput.end());
    Result r = Cli(args);
    ASSERT_EQ(r.status, 0) << cli << " " << good << ": " << r.out;
    // What was printed is the value as the schema formats it, parsed the same way.
    RunOptions parsed;
    ASSERT_TRUE(LoadRunConfig(WriteToml(TomlFor(*s, good)), &parsed).ok()) << key << " = " << good;
    const std::string printed = "  " + key + " = " + FormatOption(*s, parsed) + "  (";
    EXPECT_NE(r.out.find(printed), std::string::npos) << printed << "\n" << r.out;
    args = {"run", "--check-config", "--config", WriteToml(TomlFor(*s, good))};
    args.insert(args.end(), kInput.begin(), kInput.end());
    r = Cli(args);
    ASSERT_EQ(r.status, 0) << key << " = " << good << ": " << r.out;
    EXPECT_NE(r.out.find(printed), std::string::npos) << printed << "\n" << r.out;

    const double span = s->hi - s->lo;
    for (double bad : {s->lo - std::max(1.0, span), s->hi + std::max(1.0, span)}) {
      char text[64];
      if (s->kind == OptionKind::kInt || s->kind == OptionKind::kLong) {
        std::snprintf(text, sizeof text, "%lld", static_cast<long long>(bad));
      } else {
        std::snprintf(text, sizeof text, "%g", bad);
      }
      args = {"run", "--check-config", cli, text};
      args.insert(args.end(), with.cli.begin(), with.cli.end());
      args.insert(args.end(), kInput.begin(), kInput.end());
      r = Cli(args);
      EXPECT_EQ(r.status, 2) << cli << " " << text << ": " << r.out;
      EXPECT_NE(r.out.find(key), std::string::npos) << cli << " " << text << ": " << r.out;
      RunOptions o;
      const Status fs = LoadRunConfig(WriteToml(TomlFor(*s, text)), &o);
      EXPECT_FALSE(fs.ok()) << key << " = " << text;
      EXPECT_NE(std::string(fs.message()).find(key), std::string::npos) << fs.message();
    }
  }
}

// The command line wins over the file, the file over the default; for every kind of
// option (a number, a choice, on/off, a flag, a string).
TEST(RunOptionSchema, CommandLineOverFileOverDefault) {
  struct Case {
    const char* key;
    const char* file_value;  // as TOML writes it
    const char* cli_value;   // as the command line writes it ("" = a flag)
    const char* file_shown;  // as --check-config prints them
    const char* cli_shown;
  } cases[] = {
      {"solver.min_cutoff", "2.5", "3.5", "2.5", "3.5"},
      {"solver.method", "\"eq4\"", "lsq", "eq4", "lsq"},
      {"solver.smoothing", "false", "on", "off", "on"},
      {"run.threads", "2", "1", "2", "1"},
      {"record.csv", "\"a.csv\"", "b.csv", "a.csv", "b.csv"},
  };
  for (const Case& c : cases) {
    const OptionSpec* spec = nullptr;
    for (const OptionSpec* s : Specs())
      if (std::string(s->key) == c.key) spec = s;
    ASSERT_NE(spec, nullptr) << c.key;
    const std::string key = c.key, section = key.substr(0, key.find('.'));
    const std::string file = WriteToml("[" + section + "]\n" + key.substr(key.find('.') + 1) +
                                       " = " + c.file_value + "\n");
    std::vector<std::string> args = {"run", "--check-config", "--config", file};
    args.insert(args.end(), kInput.begin(), kInput.end());
    Result r = Cli(args);
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("  " + key + " = " + c.file_shown + "  ("), std::string::npos) << r.out;
    args.push_back(PrimaryCliName(*spec));
    args.push_back(c.cli_value);
    r = Cli(args);
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("  " + key + " = " + c.cli_shown + "  ("), std::string::npos) << r.out;
  }
}

// --threads takes what the run implements: 1 and 2.
TEST(RunOptionSchema, ThreadsBeyondWhatTheRunImplementsAreRefused) {
  for (const char* n : {"3", "4"}) {
    std::vector<std::string> args = {"run", "--check-config", "--threads", n};
    args.insert(args.end(), kInput.begin(), kInput.end());
    const Result r = Cli(args);
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("run.threads"), std::string::npos) << r.out;
  }
}

}  // namespace
}  // namespace myoface::run
