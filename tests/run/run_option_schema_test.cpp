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
#include "run_option_needs.h"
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

// Per row of the needs table (run_option_needs.h): a value of the option away from its
// default, the arguments that leave its need unmet, and those that meet it.
struct NeedCase {
  const char* key;
  std::vector<std::string> set, unmet, met;
};
std::vector<NeedCase> NeedCases() {
  const std::string preview = st::TempDir();
  const std::vector<std::string> http = {"--http", "127.0.0.1:8080"};
  const std::vector<std::string> myoface_udp = {"--udp", "127.0.0.1:9000"};
  const std::vector<std::string> vmc_udp = {"--udp", "127.0.0.1:39539", "--protocol", "vmc"};
  return {
      {"run.rt_priority", {"--rt-priority", "10"}, {"--threads", "1"}, {"--threads", "2"}},
      {"http.allow_remote", {"--http-allow-remote"}, {}, http},
      {"http.token", {"--http-token", "abcdefgh12"}, {}, http},
      {"http.fps", {"--http-fps", "5"}, {}, http},
      {"http.max_clients", {"--http-clients", "3"}, {}, http},
      {"http.calibrate_frames", {"--http-calibrate-frames", "7"}, {}, http},
      {"preview.every", {"--preview-every", "5"}, {}, {"--preview", preview}},
      {"solver.min_cutoff", {"--min-cutoff", "2"}, {"--smoothing", "off"}, {"--smoothing", "on"}},
      {"solver.beta", {"--beta", "0.5"}, {"--smoothing", "off"}, {"--smoothing", "on"}},
      {"run.retry_max", {"--retry-max", "5"}, {"--on-source-loss", "stop"}, {}},
      {"run.retry_backoff", {"--retry-backoff", "2"}, {"--on-source-loss", "stop"}, {}},
      {"stream.landmarks", {"--send-landmarks"}, vmc_udp, myoface_udp},
      {"stream.normalised_contractions", {"--normalised-contractions"}, vmc_udp, myoface_udp},
      {"stream.vmc_names", {"--vmc-names", "arkit"}, myoface_udp, vmc_udp},
      {"stream.vmc_root_position", {"--vmc-root-position"}, myoface_udp, vmc_udp},
  };
}

// The arguments a numeric option needs beside it to be taken on the command line.
std::vector<std::string> CompanionOf(const OptionSpec& s) {
  for (const NeedCase& c : NeedCases())
    if (std::string(c.key) == s.key) return c.met;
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
  return "[" + key.substr(0, dot) + "]\n" + key.substr(dot + 1) + " = " + v + "\n";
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
    const std::vector<std::string> with = CompanionOf(*s);
    std::vector<std::string> args = {"run", "--check-config", cli, good};
    args.insert(args.end(), with.begin(), with.end());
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
      args.insert(args.end(), with.begin(), with.end());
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

// Every option that only qualifies another: given on the command line without what it
// needs, a usage error naming it and the need; with the need, taken; from a file, taken
// with a note naming its key. The test's cases and the table name the same options.
TEST(RunOptionNeeds, RefusedAloneOnTheCommandLineTakenWithItsNeedNotedFromAFile) {
  std::size_t n = 0;
  const OptionNeed* needs = RunOptionNeeds(&n);
  const std::vector<NeedCase> cases = NeedCases();
  ASSERT_EQ(cases.size(), n) << "a row of the needs table without a case here, or the reverse";
  for (std::size_t i = 0; i < n; ++i) {
    const NeedCase* c = nullptr;
    for (const NeedCase& k : cases)
      if (std::string(k.key) == needs[i].key) c = &k;
    ASSERT_NE(c, nullptr) << needs[i].key;
    const OptionSpec* spec = FindOptionSpec(c->key);
    ASSERT_NE(spec, nullptr) << c->key;
    ASSERT_EQ(PrimaryCliName(*spec), c->set[0]) << c->key;
    auto run = [&](std::vector<std::string> extra, bool with_set) {
      std::vector<std::string> args = {"run", "--check-config"};
      if (with_set) args.insert(args.end(), c->set.begin(), c->set.end());
      args.insert(args.end(), extra.begin(), extra.end());
      args.insert(args.end(), kInput.begin(), kInput.end());
      return Cli(args);
    };
    Result r = run(c->unmet, true);
    EXPECT_EQ(r.status, 2) << c->key << ": " << r.out;
    const std::string refusal = c->set[0] + " does nothing without " + needs[i].needs;
    EXPECT_NE(r.out.find(refusal), std::string::npos) << refusal << "\n" << r.out;
    r = run(c->met, true);
    EXPECT_EQ(r.status, 0) << c->key << ": " << r.out;
    EXPECT_EQ(r.out.find("does nothing"), std::string::npos) << r.out;
    // The same value from a file: the value the command line gave, as the file spells it.
    RunOptions given;
    std::vector<std::string> argv = {"run", "--check-config", "--config"};
    const std::string value = c->set.size() > 1 ? c->set[1] : "true";
    const std::string toml = TomlFor(*spec, value);
    ASSERT_TRUE(LoadRunConfig(WriteToml(toml), &given).ok()) << toml;
    ASSERT_TRUE(OptionIsSet(*spec, given)) << toml << " is the default: the case proves nothing";
    argv.push_back(WriteToml(toml));
    argv.insert(argv.end(), c->unmet.begin(), c->unmet.end());
    argv.insert(argv.end(), kInput.begin(), kInput.end());
    r = Cli(argv);
    EXPECT_EQ(r.status, 0) << toml << r.out;
    const std::string note = std::string(c->key) + " in ";
    EXPECT_NE(r.out.find("note: " + note), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(needs[i].needs), std::string::npos) << r.out;
    // At its default it does nothing either way, and nothing is lost: taken.
    const RunOptions defaults;
    if (spec->kind != OptionKind::kFlag) {
      std::vector<std::string> at_default = {c->set[0], FormatOption(*spec, defaults)};
      at_default.insert(at_default.end(), c->unmet.begin(), c->unmet.end());
      r = run(at_default, false);
      EXPECT_EQ(r.status, 0) << c->key << " at its default: " << r.out;
    }
  }
}

}  // namespace
}  // namespace myoface::run
