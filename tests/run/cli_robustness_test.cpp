// Hostile inputs and failing disks against the built `myoface` executable (issue 20):
// each test makes its own bad file, device or limit, runs the command as a child process
// and checks the exit status, the message and what is left on disk. A write failure is
// made with RLIMIT_FSIZE in the child (writes past the limit fail with EFBIG, SIGXFSZ
// ignored) or /dev/full (ENOSPC), so no root, tmpfs or LD_PRELOAD is needed.
#include <arpa/inet.h>
#include <dirent.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "run_test_fixtures.h"

namespace myoface {
namespace {

struct Outcome {
  int status = -1;  ///< exit status, or 128 + signal when killed by one, -1 on timeout
  bool signalled = false;
  std::string err;  ///< stderr
  std::string out;  ///< stdout
};

struct SpawnOptions {
  long fsize_limit = -1;  ///< RLIMIT_FSIZE in bytes for the child (-1: none)
  double timeout_s = 60;
  int signal = 0;  ///< sent after `signal_after_s` (0: none)
  double signal_after_s = 0;
  int signal2 = 0;  ///< a second signal after `signal2_after_s` (0: none)
  double signal2_after_s = 0;
  std::string name = "child";  ///< stdout/stderr go to <name>.out / <name>.err
  /// The delays count from the moment the child has a handler for `signal` (its
  /// /proc/PID/status SigCgt mask), or from when its stderr holds `signal_when_err_has`.
  bool delay_from_handlers = false;
  std::string signal_when_err_has;
  bool stdin_pipe = false;  ///< stdin is a pipe whose writer stalls after `stdin_data`
  std::string stdin_data;
};

class Scratch {
 public:
  Scratch() {
    char tmpl[] = "/tmp/myoface_cli_robust_XXXXXX";
    dir_ = ::mkdtemp(tmpl);
  }
  ~Scratch() { std::system(("rm -rf '" + dir_ + "'").c_str()); }
  std::string Path(const std::string& name) const { return dir_ + "/" + name; }
  std::vector<std::string> List() const {
    std::vector<std::string> names;
    if (DIR* d = ::opendir(dir_.c_str())) {
      while (const dirent* e = ::readdir(d))
        if (e->d_name[0] != '.') names.emplace_back(e->d_name);
      ::closedir(d);
    }
    return names;
  }

 private:
  std::string dir_;
};

std::string ReadText(const std::string& path) { return test::ReadAll(path); }

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

bool Exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

// True once process `pid` has a handler for `sig` (SigCgt in /proc/PID/status).
bool CatchesSignal(pid_t pid, int sig) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("SigCgt:", 0) == 0) {
      const unsigned long long mask = std::strtoull(line.c_str() + 7, nullptr, 16);
      return (mask >> (sig - 1)) & 1u;
    }
  }
  return false;
}

// Runs `myoface args...` with stdout/stderr in files of `scratch`.
Outcome RunCli(const Scratch& scratch, const std::vector<std::string>& args,
               const SpawnOptions& opt = {}) {
  const std::string out_path = scratch.Path(opt.name + ".out"),
                    err_path = scratch.Path(opt.name + ".err");
  std::vector<std::string> argv = {MYOFACE_CLI};
  argv.insert(argv.end(), args.begin(), args.end());
  // Emptied before the fork: the parent reads err_path while the child runs, and must not
  // see the previous run's lines.
  std::remove(out_path.c_str());
  std::remove(err_path.c_str());
  int stall[2] = {-1, -1};
  if (opt.stdin_pipe && ::pipe(stall) != 0) return Outcome{};
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int out = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int in = opt.stdin_pipe ? stall[0] : ::open("/dev/null", O_RDONLY);
    if (opt.stdin_pipe) ::close(stall[1]);
    ::dup2(out, 1);
    ::dup2(err, 2);
    ::dup2(in, 0);
    if (opt.fsize_limit >= 0) {
      ::signal(SIGXFSZ, SIG_IGN);  // a write past the limit then fails with EFBIG
      rlimit r{static_cast<rlim_t>(opt.fsize_limit), static_cast<rlim_t>(opt.fsize_limit)};
      ::setrlimit(RLIMIT_FSIZE, &r);
    }
    std::vector<char*> cargv;
    for (auto& a : argv) cargv.push_back(&a[0]);
    cargv.push_back(nullptr);
    ::execv(cargv[0], cargv.data());
    ::_exit(127);
  }
  if (opt.stdin_pipe) {
    ::close(stall[0]);
    // Then the write end stays open: the writer stalls. (A pipe holds 64 KiB.)
    const ssize_t n = ::write(stall[1], opt.stdin_data.data(), opt.stdin_data.size());
    (void)n;
  }
  Outcome o;
  const auto start = std::chrono::steady_clock::now();
  auto clock = start;  // the signal delays count from here
  bool armed = !opt.delay_from_handlers && opt.signal_when_err_has.empty();
  bool sent = false, sent2 = false;
  int wstatus = 0;
  for (;;) {
    const pid_t r = ::waitpid(pid, &wstatus, WNOHANG);
    if (r == pid) break;
    const auto now = std::chrono::steady_clock::now();
    if (!armed && opt.delay_from_handlers && CatchesSignal(pid, opt.signal)) armed = true;
    if (!armed && !opt.signal_when_err_has.empty() &&
        ReadText(err_path).find(opt.signal_when_err_has) != std::string::npos)
      armed = true;
    if (!armed) clock = now;
    const double total = std::chrono::duration<double>(now - start).count();
    const double t = std::chrono::duration<double>(now - clock).count();
    if (opt.signal != 0 && !sent && armed && t >= opt.signal_after_s) {
      ::kill(pid, opt.signal);
      sent = true;
    }
    if (opt.signal2 != 0 && !sent2 && armed && t >= opt.signal2_after_s) {
      ::kill(pid, opt.signal2);
      sent2 = true;
    }
    if (total > opt.timeout_s) {
      if (opt.stdin_pipe) ::close(stall[1]);
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &wstatus, 0);
      o.status = -1;
      o.err = ReadText(err_path);
      return o;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (opt.stdin_pipe) ::close(stall[1]);
  if (WIFEXITED(wstatus)) {
    o.status = WEXITSTATUS(wstatus);
  } else if (WIFSIGNALED(wstatus)) {
    o.status = 128 + WTERMSIG(wstatus);
    o.signalled = true;
  }
  o.err = ReadText(err_path);
  o.out = ReadText(out_path);
  return o;
}

int ExitFor(int sig) { return 128 + sig; }

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// A landmark CSV of `frames` neutral frames of the default rig.
std::string NeutralCsv(const Scratch& s, int frames) {
  rigc::LoadedRig rig;
  EXPECT_TRUE(test::LoadDefaultRig(&rig).ok());
  std::vector<float> c(static_cast<std::size_t>(rig.rig()->num_muscles()), 0.0f);
  std::string text = "frame";
  for (int k = 0; k < 68; ++k) text += ",x" + std::to_string(k) + ",y" + std::to_string(k);
  text += "\n";
  for (int f = 0; f < frames; ++f) {
    const Landmarks lm = test::ProjectRig(*rig.rig(), c, 1.6f, 320.0f + 0.3f * (f % 3), 240.0f);
    text += std::to_string(f);
    char buf[64];
    for (int k = 0; k < 68; ++k) {
      std::snprintf(buf, sizeof buf, ",%.3f,%.3f", lm.x_px[k], lm.y_px[k]);
      text += buf;
    }
    text += "\n";
  }
  const std::string path = s.Path("neutral.csv");
  WriteText(path, text);
  return path;
}

// std::stoi threw std::out_of_range for a camera number beyond an int: SIGABRT, and
// --check-config called the config OK. Now every way of giving it is a usage error.
TEST(CliRobustness, CameraNumberTooLargeIsAUsageErrorNotAnAbort) {
  Scratch s;
  const std::string huge = "99999999999999999999";
  WriteText(s.Path("cam.toml"), "[input]\ncamera = \"" + huge + "\"\n");
  const std::vector<std::vector<std::string>> runs = {
      {"run", "--camera", huge},
      {"run", "--input", "camera:" + huge},
      {"run", "--config", s.Path("cam.toml"), "--check-config"},
      {"detect", "camera:" + huge}};
  for (const auto& args : runs) {
    const Outcome o = RunCli(s, args);
    EXPECT_EQ(o.status, 2) << args[1] << ": " << o.err;
    EXPECT_FALSE(o.signalled);
    EXPECT_TRUE(Has(o.err, "camera number")) << o.err;
  }
}

// The calibration window is allocated at start-up: 2 000 000 000 frames was a
// std::bad_alloc escaping main (SIGABRT). The command line has the config key's range.
TEST(CliRobustness, CommandLineValuesHaveTheConfigRanges) {
  Scratch s;
  const std::string csv = NeutralCsv(s, 3);
  Outcome o = RunCli(s, {"run", "--landmarks", csv, "--calibrate-neutral", "2000000000"});
  EXPECT_EQ(o.status, 2) << o.err;
  EXPECT_TRUE(Has(o.err, "calibration.neutral_frames")) << o.err;
  o = RunCli(s, {"detect", s.Path("none.png"), "--max-width", "2000000000"});
  EXPECT_EQ(o.status, 2) << o.err;
  // A contact sheet is checked before it is allocated: unknown names, and its size.
  o = RunCli(s, {"render", "--contact-sheet", "--expressions", "no_such_expression", "-o",
                 s.Path("sheet.png")});
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_TRUE(Has(o.err, "no_such_expression")) << o.err;
  std::string many = "happiness";
  for (int i = 0; i < 200; ++i) many += ",happiness";
  o = RunCli(s, {"render", "--contact-sheet", "--expressions", many, "--size", "4096", "-o",
                 s.Path("sheet.png")});
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_TRUE(Has(o.err, "more than")) << o.err;
  EXPECT_FALSE(Exists(s.Path("sheet.png")));
}

// `calibrate -o /dev/full`: the failed fclose was followed by a second fclose of the same
// FILE (heap double free, SIGABRT). Now exit 1 naming the path and the reason; with a
// file-size limit the old calibration file is kept whole, no temporary left behind.
TEST(CliRobustness, CalibrateOnAFullDiskFailsCleanlyAndKeepsTheOldFile) {
  Scratch s;
  const std::string csv = NeutralCsv(s, 10);
  Outcome o = RunCli(
      s, {"calibrate", "--landmarks", csv, "--neutral-only", "--frames", "10", "-o", "/dev/full"});
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_FALSE(o.signalled);
  EXPECT_TRUE(Has(o.err, "/dev/full")) << o.err;
  EXPECT_TRUE(Has(o.err, "No space left")) << o.err;
  const std::string cal = s.Path("cal.txt");
  WriteText(cal, "OLD");
  SpawnOptions limited;
  limited.fsize_limit = 64;  // the calibration text is longer than this
  o = RunCli(s, {"calibrate", "--landmarks", csv, "--neutral-only", "--frames", "10", "-o", cal},
             limited);
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_EQ(ReadText(cal), "OLD");
  for (const std::string& name : s.List())  // no temporary left next to it
    EXPECT_TRUE(name == "cal.txt" || name == "neutral.csv" || name.rfind("child.", 0) == 0) << name;
}

// `render -o` and `export-gltf -o` on a full disk printed "wrote ..." with exit 0 and left
// a truncated file. Now exit 1, and the destination is absent (or its old content kept).
TEST(CliRobustness, RenderAndGltfOnAFullDiskFailAndLeaveNoTruncatedFile) {
  Scratch s;
  SpawnOptions limited;
  limited.fsize_limit = 1000;
  Outcome o = RunCli(s, {"render", "-o", s.Path("face.png")}, limited);
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_FALSE(Has(o.out, "wrote")) << o.out;
  EXPECT_FALSE(Exists(s.Path("face.png")));
  o = RunCli(s, {"render", "-o", "/dev/full"});
  EXPECT_EQ(o.status, 1) << o.err;
  WriteText(s.Path("face.glb"), "OLD");
  o = RunCli(s, {"export-gltf", "-o", s.Path("face.glb")}, limited);
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_EQ(ReadText(s.Path("face.glb")), "OLD");
  // Without the limit both succeed (the checks are not what fails).
  o = RunCli(s, {"render", "-o", s.Path("face.png")});
  EXPECT_EQ(o.status, 0) << o.err;
  EXPECT_GT(ReadText(s.Path("face.png")).size(), 1000u);
}

// ~40 000 dotted key components overflowed toml++'s stack (SIGSEGV, --check-config too).
TEST(CliRobustness, DeepTomlKeysAreAConfigErrorNotAStackOverflow) {
  Scratch s;
  std::string key = "a";
  for (int i = 0; i < 40000; ++i) key += ".a";
  WriteText(s.Path("keys.toml"), key + " = 1\n");
  WriteText(s.Path("table.toml"), "[" + key + "]\n");
  for (const char* name : {"keys.toml", "table.toml"}) {
    const Outcome o = RunCli(s, {"run", "--config", s.Path(name), "--check-config"});
    EXPECT_EQ(o.status, 2) << name << ": " << o.err;
    EXPECT_FALSE(o.signalled);
    EXPECT_TRUE(Has(o.err, "dotted components")) << o.err;
  }
}

// Rig files were read whole before any check: a 600 MB sparse .myo took 1 GB and 11 s
// before "magic is 00 00 00 00"; /dev/zero was a bad_alloc. Now refused from fstat.
TEST(CliRobustness, RigFilesAreCheckedBeforeTheyAreRead) {
  Scratch s;
  const std::string big = s.Path("big.myo");
  {
    const int fd = ::open(big.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::ftruncate(fd, 600LL << 20), 0);  // sparse: no disk used
    ::close(fd);
  }
  ASSERT_EQ(::symlink("/dev/zero", s.Path("zero.myo").c_str()), 0);
  ASSERT_EQ(::symlink("/dev/zero", s.Path("zero.json").c_str()), 0);
  ASSERT_EQ(::mkfifo(s.Path("fifo.myo").c_str(), 0644), 0);  // no writer: open must not block
  const std::pair<const char*, const char*> cases[] = {{"big.myo", "more than"},
                                                       {"zero.myo", "not a regular file"},
                                                       {"zero.json", "not a regular file"},
                                                       {"fifo.myo", "not a regular file"}};
  for (const auto& [name, reason] : cases) {
    SpawnOptions quick;
    quick.timeout_s = 20;
    const Outcome o = RunCli(s, {"inspect", "--rig", s.Path(name)}, quick);
    EXPECT_NE(o.status, 0) << name;
    EXPECT_NE(o.status, -1) << name << ": timed out";
    EXPECT_FALSE(o.signalled) << name;
    EXPECT_TRUE(Has(o.err, reason)) << name << ": " << o.err;
  }
}

// The OBJ of a rig JSON: `mtllib /dev/zero` was opened and read until the OOM killer, a
// `nan` vertex became 0 0 0, a face index beyond an int wrapped to a valid vertex.
TEST(CliRobustness, ObjMaterialsNanVerticesAndOverflowingIndicesAreRejected) {
  Scratch s;
  const std::string dir = s.Path("rig");
  ASSERT_EQ(RunCli(s, {"generate-rig", "-o", dir}).status, 0);
  const std::string obj = ReadText(dir + "/face.obj");
  ASSERT_FALSE(obj.empty());
  SpawnOptions quick;
  quick.timeout_s = 30;
  // Materials are never read: the rig loads, quickly.
  WriteText(dir + "/face.obj", "mtllib /dev/zero\n" + obj);
  Outcome o = RunCli(s, {"inspect", "--rig", dir + "/rig.json"}, quick);
  EXPECT_EQ(o.status, 0) << o.err;
  const std::size_t first_v = obj.find("\nv ") + 1;
  const std::size_t first_f = obj.find("\nf ") + 1;
  ASSERT_GT(first_v, 0u);
  ASSERT_GT(first_f, 0u);
  const std::pair<std::string, const char*> bad[] = {
      {obj.substr(0, first_v) + "v nan 0 0\n" + obj.substr(first_v), "not a finite number"},
      {obj.substr(0, first_v) + "v 1e999 0 0\n" + obj.substr(first_v), "not a finite number"},
      {obj.substr(0, first_f) + "f 1 2 4294967297\n" + obj.substr(first_f), "face index"}};
  for (const auto& [text, reason] : bad) {
    WriteText(dir + "/face.obj", text);
    o = RunCli(s, {"inspect", "--rig", dir + "/rig.json"}, quick);
    EXPECT_NE(o.status, 0) << reason;
    EXPECT_FALSE(o.signalled);
    EXPECT_TRUE(Has(o.err, reason)) << o.err;
  }
}

// A Y4M of `frames` 64x48 gray frames, then `tail` (junk, a cut marker, ...).
std::string Y4m(const Scratch& s, const char* name, int frames, const std::string& tail) {
  std::string text = "YUV4MPEG2 W64 H48 F30:1 Ip A1:1 Cmono\n";
  for (int f = 0; f < frames; ++f)
    text += "FRAME\n" + std::string(64 * 48, static_cast<char>(40 + f));
  text += tail;
  WriteText(s.Path(name), text);
  return s.Path(name);
}

// Every line of a CSV record has the header's field count and ends with a newline.
// An empty file is whole too (the record writes its header with the first row).
void ExpectWholeCsv(const std::string& path, std::size_t* rows) {
  const std::string text = ReadText(path);
  *rows = 0;
  if (text.empty()) return;
  EXPECT_EQ(text.back(), '\n') << path << " ends inside a row";
  std::size_t fields = 0, count = 0, start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) break;
    const std::size_t n =
        static_cast<std::size_t>(std::count(text.begin() + static_cast<long>(start),
                                            text.begin() + static_cast<long>(end), ',')) +
        1;
    if (count == 0) fields = n;
    EXPECT_EQ(n, fields) << path << " row " << count;
    ++count;
    start = end + 1;
  }
  *rows = count > 0 ? count - 1 : 0;
}

// A FAP file: the header's frame count equals the frames it holds (two lines each).
void ExpectWholeFap(const std::string& path, std::size_t* frames) {
  const std::string text = ReadText(path);
  ASSERT_FALSE(text.empty()) << path << " is empty: no header";
  EXPECT_EQ(text.back(), '\n');
  const std::size_t lines = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  ASSERT_GE(lines, 1u);
  EXPECT_EQ((lines - 1) % 2, 0u) << path << ": half a frame";
  std::istringstream header(text.substr(0, text.find('\n')));
  std::string version, name;
  double rate = 0;
  std::size_t count = 0;
  header >> version >> name >> rate >> count;
  EXPECT_EQ(version, "2.1");
  EXPECT_EQ(count, (lines - 1) / 2) << path << ": header count";
  *frames = (lines - 1) / 2;
}

// A Y4M that loses sync (junk between frames, a lowercase or overlong FRAME line, a file
// cut inside the marker) was treated as a lost camera: reopened and replayed for ever.
// A file is not a camera: the run ends with status 1 naming the frame, outputs whole.
TEST(CliRobustness, Y4mThatLosesSyncEndsTheRunWithStatusOne) {
  Scratch s;
  const std::pair<const char*, std::string> tails[] = {
      {"junk", "garbage between frames\n"},
      {"lower", "frame\n" + std::string(64 * 48, 'x')},
      {"long", "FRAME" + std::string(2000, 'X') + "\n"},
      {"cut", "FRA"}};
  for (const auto& [name, tail] : tails) {
    const std::string clip = Y4m(s, "clip.y4m", 3, tail);
    const std::string record = s.Path(std::string(name) + ".csv");
    SpawnOptions opt;
    opt.timeout_s = 90;
    const Outcome o = RunCli(s, {"run", "--input", clip, "--record", record, "--quiet"}, opt);
    EXPECT_EQ(o.status, 1) << name << ": " << o.err;
    EXPECT_TRUE(Has(o.err, "frame 3")) << name << ": " << o.err;
    std::size_t rows = 0;
    ExpectWholeCsv(record, &rows);
    EXPECT_EQ(rows, 3u) << name << ": frames replayed?";
  }
}

// A run whose only input cannot be decoded (a truncated PGM, a header claiming
// 99999x99999) printed a clear message and exited 0: the job was not done, status 1.
TEST(CliRobustness, NoFrameOfAFiniteInputIsExitStatusOne) {
  Scratch s;
  ASSERT_EQ(::mkdir(s.Path("frames").c_str(), 0755), 0);
  WriteText(s.Path("frames/a.pgm"), "P5\n640 480\n255\n" + std::string(100, 'x'));
  WriteText(s.Path("frames/b.pgm"), "P5\n99999 99999\n255\nx");
  SpawnOptions opt;
  opt.timeout_s = 90;
  Outcome o = RunCli(s, {"run", "--input", s.Path("frames"), "--quiet"}, opt);
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_TRUE(Has(o.err, "no frame of")) << o.err;
  o = RunCli(s, {"detect", s.Path("frames"), "--quiet"}, opt);
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_TRUE(Has(o.err, "no frame of")) << o.err;
}

// `run --landmarks a.csv --record a.csv`, `detect img --csv img`, `--record X --fap X`:
// the truncating open destroyed the input. Now a usage error before anything is opened.
TEST(CliRobustness, AnOutputThatIsAnInputOrAnotherOutputIsRefused) {
  Scratch s;
  const std::string csv = NeutralCsv(s, 3);
  const std::string before = ReadText(csv);
  ASSERT_EQ(::symlink(csv.c_str(), s.Path("link.csv").c_str()), 0);
  const std::vector<std::vector<std::string>> runs = {
      {"run", "--landmarks", csv, "--record", csv},
      {"run", "--landmarks", csv, "--record-landmarks", s.Path("link.csv")},
      {"run", "--landmarks", csv, "--record", s.Path("x.out"), "--fap", s.Path("x.out")},
      {"detect", csv, "--csv", csv},
      {"calibrate", "--landmarks", csv, "-o", csv}};
  for (const auto& args : runs) {
    const Outcome o = RunCli(s, args);
    EXPECT_EQ(o.status, 2) << args[0] << " " << args[3] << ": " << o.err;
    EXPECT_TRUE(Has(o.err, "input") || Has(o.err, "same file")) << o.err;
    EXPECT_EQ(ReadText(csv), before) << "the input was touched";
  }
  EXPECT_FALSE(Exists(s.Path("x.out")));
}

// Every command that writes a file refuses to write it over one of its inputs (before it
// opens or reads anything), and leaves the input as it was.
TEST(CliRobustness, EveryCommandRefusesToWriteOverItsInput) {
  Scratch s;
  const std::string rig = s.Path("rig.json");
  { std::ofstream(rig) << ReadText(std::string(MYOFACE_SOURCE_DIR) + "/models/default/rig.json"); }
  const std::string before = ReadText(rig);
  ASSERT_FALSE(before.empty());
  ASSERT_EQ(::mkdir(s.Path("waters").c_str(), 0755), 0);
  const std::string dat = s.Path("waters") + "/muscle.dat";
  { std::ofstream(dat) << "unchanged\n"; }
  const std::vector<std::vector<std::string>> runs = {
      {"compile", rig, "-o", rig},
      {"compile-landmarks", rig, "-o", rig},
      {"render", "--rig", rig, "-o", rig},
      {"export-gltf", "--rig", rig, "-o", rig},
      {"deform", "--rig", rig, "--expression", "happiness", "-o", rig},
      {"import-waters", s.Path("waters"), "-o", dat}};
  for (const auto& args : runs) {
    const Outcome o = RunCli(s, args);
    EXPECT_EQ(o.status, 2) << args[0] << ": " << o.err;
    EXPECT_TRUE(Has(o.err, "input") || Has(o.err, "same file")) << args[0] << ": " << o.err;
    EXPECT_EQ(ReadText(rig), before) << args[0] << " touched its input";
  }
  EXPECT_EQ(ReadText(dat), "unchanged\n");
}

// A disk that fills during a run: rows were cut mid-line, the next write appended to the
// half row, only one output's failure was logged, the FAP header claimed every frame,
// and the status was 0. Now each file keeps whole rows (its header count fixed to what
// it holds), each output's failure is logged, and the status is 1.
TEST(CliRobustness, AFullDiskLeavesWholeFilesAndFailsTheRun) {
  Scratch s;
  const std::string csv = NeutralCsv(s, 400);
  SpawnOptions limited;
  limited.fsize_limit = 40000;  // the landmark input is read, not written: only outputs hit it
  limited.timeout_s = 90;
  const Outcome o = RunCli(s,
                           {"run", "--landmarks", csv, "--record", s.Path("r.csv"), "--fap",
                            s.Path("f.fap"), "--record-landmarks", s.Path("l.csv"), "--quiet"},
                           limited);
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_FALSE(o.signalled);
  for (const char* name : {"r.csv", "f.fap", "l.csv"})
    EXPECT_TRUE(Has(o.err, std::string(name) + "\": write failed")) << name << ": " << o.err;
  std::size_t rows = 0, lm_rows = 0, frames = 0;
  ExpectWholeCsv(s.Path("r.csv"), &rows);
  ExpectWholeCsv(s.Path("l.csv"), &lm_rows);
  ExpectWholeFap(s.Path("f.fap"), &frames);
  EXPECT_LT(rows, 400u);
  EXPECT_LT(frames, 400u);
  // Every requested output failing (a full device, a missing directory): status 1 too.
  const Outcome all = RunCli(s, {"run", "--landmarks", csv, "--record", "/dev/full",
                                 "--record-landmarks", s.Path("no/such/dir/l.csv"), "--quiet"});
  EXPECT_EQ(all.status, 1) << all.err;
}

// The same on a real full filesystem: a 64 KiB tmpfs (ENOSPC from the kernel's own
// filesystem, not a resource limit), shared by all three outputs, so they fill it in turn
// and each meets the full disk at another point of its buffer. Needs root to mount (CI
// runs as root); otherwise it skips and says why.
TEST(CliRobustness, ASmallTmpfsThatFillsLeavesWholeFilesAndFailsTheRun) {
  Scratch s;
  const std::string mnt = s.Path("tmpfs");
  ::mkdir(mnt.c_str(), 0755);
  if (::geteuid() != 0 ||
      std::system(("mount -t tmpfs -o size=64k tmpfs '" + mnt + "' 2>/dev/null").c_str()) != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (needs root and CAP_SYS_ADMIN)";
  struct Unmount {
    std::string at;
    ~Unmount() { (void)std::system(("umount -l '" + at + "'").c_str()); }
  } unmount{mnt};
  const std::string csv = NeutralCsv(s, 600);
  SpawnOptions o;
  o.timeout_s = 90;
  const Outcome r = RunCli(s,
                           {"run", "--landmarks", csv, "--record", mnt + "/r.csv", "--fap",
                            mnt + "/f.fap", "--record-landmarks", mnt + "/l.csv", "--quiet"},
                           o);
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_FALSE(r.signalled);
  EXPECT_TRUE(Has(r.err, "No space left on device")) << r.err;
  std::size_t rows = 0, lm_rows = 0, frames = 0;
  ExpectWholeCsv(mnt + "/r.csv", &rows);
  ExpectWholeCsv(mnt + "/l.csv", &lm_rows);
  ExpectWholeFap(mnt + "/f.fap", &frames);
  EXPECT_LT(rows + lm_rows + frames, 3u * 600u) << "the 64 KiB filesystem held every output whole";
}

// Signals at any moment end the run cleanly with 128 + signal: during model loading, and
// while the input read blocks (stdin from a writer that stalls) in both thread modes;
// SIGUSR1 is ignored; a second signal ends a run at once.
TEST(CliRobustness, SignalsEndTheRunCleanlyWithTheirStatus) {
#if defined(MYOFACE_TEST_EMULATED)
  // The "handlers are installed" probe reads SigCgt in /proc/PID/status; under qemu-user
  // that is qemu's own set (it catches every signal), so the signal can arrive before the
  // program's handlers exist and the default action ends it. Natively this test runs.
  GTEST_SKIP() << "under an emulator the signal-handler probe sees the emulator's handlers";
#endif
  Scratch s;
  struct Case {
    int signal;
    double after_s;
    const char* threads;
    int status;
  };
  // At 1 s the landmark model is loading (or the run just started); at 6 s the run waits
  // for frame 2 that never comes.
  const Case cases[] = {{SIGINT, 1.0, "1", 130},  {SIGTERM, 1.0, "2", 143},
                        {SIGTERM, 6.0, "1", 143}, {SIGINT, 6.0, "2", 130},
                        {SIGHUP, 6.0, "2", 129},  {SIGALRM, 6.0, "1", 142}};
  // A Y4M header and two frames, then nothing: the read of frame 2 blocks.
  // At 2 fps with --realtime, frame 1 comes 0.5 s after frame 0, so the status line
  // ("frame 2 ") says both were handled.
  std::string two = ReadText(Y4m(s, "two.y4m", 2, ""));
  two.replace(two.find("F30:1"), 5, "F2:1");
  for (const Case& c : cases) {
    SpawnOptions opt;
    opt.stdin_pipe = true;
    opt.stdin_data = two;
    // Early: from the moment the handlers exist (the model is loading then). Under way:
    // 1 s after the status line says frame 1 was handled (frame 2 follows at once; then
    // the read of frame 3 blocks).
    if (c.after_s > 5) {
      opt.signal_when_err_has = "frame 2 ";
      opt.signal_after_s = 1.0;
    } else {
      opt.delay_from_handlers = true;
    }
    opt.signal = c.signal;
    if (c.after_s < 5) opt.signal_after_s = 0.2;
    opt.timeout_s = 90;
    const std::string record = s.Path("sig.csv"), fap = s.Path("sig.fap");
    std::remove(record.c_str());
    std::remove(fap.c_str());
    const Outcome o = RunCli(s,
                             {"run", "--input", "-", "--threads", c.threads, "--record", record,
                              "--fap", fap, "--status-every", "0.05", "--realtime"},
                             opt);
    SCOPED_TRACE(std::string("signal ") + std::to_string(c.signal) + ", threads " + c.threads);
    EXPECT_EQ(o.status, c.status) << "signal " << c.signal << " at " << c.after_s << " s, threads "
                                  << c.threads << ": " << o.err;
    EXPECT_FALSE(o.signalled);
    std::size_t rows = 0, frames = 0;
    if (c.after_s > 5) {  // the run was under way: both files exist, whole, with 2 frames
      ExpectWholeCsv(record, &rows);
      ExpectWholeFap(fap, &frames);
      EXPECT_EQ(rows, 2u);
      EXPECT_EQ(frames, 2u);
    } else {  // stopped during start-up: whatever exists is whole
      if (Exists(record)) ExpectWholeCsv(record, &rows);
      if (Exists(fap)) ExpectWholeFap(fap, &frames);
    }
  }
  SpawnOptions usr1;
  usr1.stdin_pipe = true;
  usr1.stdin_data = two;
  usr1.signal_when_err_has = "frame 2 ";
  usr1.signal = SIGUSR1;
  usr1.signal_after_s = 0.2;
  usr1.signal2 = SIGTERM;
  usr1.signal2_after_s = 1.0;
  usr1.timeout_s = 90;
  const Outcome o =
      RunCli(s, {"run", "--input", "-", "--status-every", "0.05", "--realtime"}, usr1);
  EXPECT_EQ(o.status, 143) << "SIGUSR1 must not end the run: " << o.err;
}

// A named FIFO as the input (a Y4M stream, a tracker's landmark CSV) whose writer stalls
// after two frames: SIGINT and SIGTERM end the run with 130 / 143 in both thread modes,
// and the record and the FAP file are whole with both frames. The reads wait in poll()
// and look at the stop flag between waits, so neither EINTR in the reading thread nor a
// wake-up signal is needed (the pipelined capture thread has the stop signals blocked).
TEST(CliRobustness, AFifoInputWhoseWriterStallsEndsOnTheSignalWithWholeFiles) {
#if defined(MYOFACE_TEST_EMULATED)
  GTEST_SKIP() << "under an emulator the signal-handler probe sees the emulator's handlers";
#endif
  Scratch s;
  // Two frames at 2 fps with --realtime: frame 1 comes 0.5 s after frame 0, so the status
  // line ("frame 2 ") says both were handled; then the read of frame 3 waits.
  std::string y4m = ReadText(Y4m(s, "two.y4m", 2, ""));
  y4m.replace(y4m.find("F30:1"), 5, "F2:1");
  const std::string csv = ReadText(NeutralCsv(s, 2));
  struct Case {
    int signal;
    const char* threads;
    int status;
  };
  const Case cases[] = {
      {SIGINT, "1", 130}, {SIGTERM, "1", 143}, {SIGINT, "2", 130}, {SIGTERM, "2", 143}};
  for (const bool landmarks : {false, true}) {
    for (const Case& c : cases) {
      SCOPED_TRACE(std::string(landmarks ? "landmark CSV" : "Y4M") + ", signal " +
                   std::to_string(c.signal) + ", threads " + c.threads);
      // Named as the format it carries: the input is chosen by its extension.
      const std::string fifo = s.Path(landmarks ? "in.csv" : "in.y4m"), record = s.Path("fifo.csv"),
                        fap = s.Path("fifo.fap");
      std::remove(fifo.c_str());
      std::remove(record.c_str());
      std::remove(fap.c_str());
      ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
      // O_RDWR opens a FIFO without waiting for a reader; the bytes wait in the pipe (it
      // holds 64 KiB) and the end stays open: the writer stalls.
      const int writer = ::open(fifo.c_str(), O_RDWR | O_CLOEXEC);
      ASSERT_GE(writer, 0);
      const std::string& data = landmarks ? csv : y4m;
      ASSERT_EQ(::write(writer, data.data(), data.size()), static_cast<ssize_t>(data.size()));
      SpawnOptions opt;
      opt.signal_when_err_has = "frame 2 ";
      opt.signal = c.signal;
      opt.signal_after_s = 0.5;
      opt.timeout_s = 60;  // a guard: the run ends well within a second of the signal
      std::vector<std::string> args = {"run",     landmarks ? "--landmarks" : "--input",
                                       fifo,      "--threads",
                                       c.threads, "--record",
                                       record,    "--fap",
                                       fap,       "--status-every",
                                       "0.05",    "--realtime"};
      if (landmarks) args.insert(args.end(), {"--fps", "2"});
      const Outcome o = RunCli(s, args, opt);
      ::close(writer);
      EXPECT_EQ(o.status, c.status) << o.err;
      EXPECT_FALSE(o.signalled);
      std::size_t rows = 0, frames = 0;
      ExpectWholeCsv(record, &rows);
      ExpectWholeFap(fap, &frames);
      EXPECT_EQ(rows, 2u);
      EXPECT_EQ(frames, 2u);
    }
  }
}

// A second stop signal ends the run at once, but first writes what the files had buffered
// (a best-effort flush from the handler, async-signal-safe): the frames handled so far are
// on disk, whole, and the FAP header counts them. Without it, the files held their
// headers only (the few frames of a short run never leave the 32 KiB buffers).
TEST(CliRobustness, ASecondSignalWritesTheBuffersBeforeItExits) {
#if defined(MYOFACE_TEST_EMULATED)
  GTEST_SKIP() << "under an emulator the signal-handler probe sees the emulator's handlers";
#endif
  Scratch s;
  const std::string csv = NeutralCsv(s, 3000);
  const std::string record = s.Path("r.csv"), fap = s.Path("r.fap");
  SpawnOptions opt;
  opt.signal_when_err_has = "frame 3";  // the status line: frames are under way
  opt.signal = SIGTERM;
  opt.signal_after_s = 0.5;
  // 50 ms after the first (two at once would merge into one pending signal), while the
  // loop still waits out the 200 ms pace of a 5 fps input and has not acted on the first.
  opt.signal2 = SIGTERM;
  opt.signal2_after_s = 0.55;
  opt.timeout_s = 60;
  const Outcome o = RunCli(s,
                           {"run", "--landmarks", csv, "--fps", "5", "--realtime", "--status-every",
                            "0.05", "--record", record, "--fap", fap},
                           opt);
  EXPECT_EQ(o.status, 143) << o.err;
  EXPECT_FALSE(o.signalled);
  EXPECT_TRUE(Has(o.err, "second signal")) << o.err;
  std::size_t rows = 0, frames = 0;
  ExpectWholeCsv(record, &rows);
  ExpectWholeFap(fap, &frames);
  EXPECT_GT(rows, 0u) << "the buffered rows were written";
  EXPECT_GT(frames, 0u) << "the buffered FAP frames were written";
  EXPECT_LT(frames, 3000u);
}

// `run --landmarks` renumbered rows 0..N-1 at 1/30 s: a 33 000 s gap became 33 ms. The
// file's frame numbers are the clock now: the record's frame and time columns follow them.
TEST(CliRobustness, LandmarkFilesKeepTheirFrameNumbersAndTiming) {
  Scratch s;
  const std::string dense = ReadText(NeutralCsv(s, 4));
  // Rows 0, 1, 2, 3 renumbered 0, 1, 2, 990000 (a gap of 9.2 hours at 30 fps).
  std::istringstream in(dense);
  std::string line, text;
  std::getline(in, line);
  text = line + "\n";
  const char* numbers[] = {"0", "1", "2", "990000"};
  for (const char* n : numbers) {
    std::getline(in, line);
    text += n + line.substr(line.find(',')) + "\n";
  }
  WriteText(s.Path("gap.csv"), text);
  const Outcome o = RunCli(s, {"run", "--landmarks", s.Path("gap.csv"), "--fps", "30", "--record",
                               s.Path("r.csv"), "--quiet"});
  ASSERT_EQ(o.status, 0) << o.err;
  std::istringstream rec(ReadText(s.Path("r.csv")));
  std::getline(rec, line);
  ASSERT_EQ(line.rfind("frame,time,", 0), 0u) << line;
  const double times[] = {0.0, 1.0 / 30, 2.0 / 30, 990000.0 / 30};
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(std::getline(rec, line)) << "row " << i;
    EXPECT_EQ(line.substr(0, line.find(',')), numbers[i]);
    const double t = std::strtod(line.c_str() + line.find(',') + 1, nullptr);
    EXPECT_NEAR(t, times[i], 1e-3) << "row " << i;
  }
}

// Starts `myoface receive` in the background (stdout/stderr in rx.out/rx.err); returns its
// port once it listens (0 if it never did).
int StartReceiver(const Scratch& s, const std::vector<std::string>& args, std::thread* thread,
                  Outcome* outcome) {
  SpawnOptions opt;
  opt.name = "rx";
  opt.timeout_s = 60;
  std::remove(s.Path("rx.err").c_str());
  *thread = std::thread([=, &s] { *outcome = RunCli(s, args, opt); });
  for (int i = 0; i < 1000; ++i) {
    const std::string err = ReadText(s.Path("rx.err"));
    const std::size_t at = err.find(" port ");
    if (at != std::string::npos && err.find(" for ", at) != std::string::npos)
      return std::atoi(err.c_str() + at + 6);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return 0;
}

void SendUdp(int port, const std::string& bytes) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<uint16_t>(port));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  (void)::sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to),
                 sizeof to);
  ::close(fd);
}

// An OSC string: bytes, NUL, padded to 4.
std::string OscString(const std::string& text) {
  std::string out = text;
  out.push_back('\0');
  while (out.size() % 4) out.push_back('\0');
  return out;
}

// `receive --csv`: the first names fixed the columns for good (frames of another rig were
// dropped as "names unknown"); names were printed raw (terminal escapes, newlines) and
// every rejected datagram printed a line. Now a name change starts the next file
// (out.csv, out-2.csv, each with its header), names are escaped, rejections rate-limited.
TEST(CliRobustness, ReceiveFollowsNameChangesEscapesNamesAndLimitsRejectionLines) {
  Scratch s;
  const std::string csv = NeutralCsv(s, 30);
  // A second rig: the generated default face with one muscle renamed.
  rigc::LoadedRig rig;
  ASSERT_TRUE(test::LoadDefaultRig(&rig).ok());
  ASSERT_EQ(RunCli(s, {"generate-rig", "-o", s.Path("rig2")}).status, 0);
  std::string json = ReadText(s.Path("rig2/rig.json"));
  const std::string muscle = std::string("\"") + rig.rig()->muscle(0).name + "\"";
  ASSERT_NE(json.find(muscle), std::string::npos) << muscle;
  for (std::size_t at = json.find(muscle); at != std::string::npos; at = json.find(muscle))
    json.replace(at, muscle.size(), "\"renamed_muscle\"");  // everywhere it is referred to
  WriteText(s.Path("rig2/rig.json"), json);

  std::thread rx;
  Outcome received;
  const int port = StartReceiver(
      s, {"receive", "--port", "0", "--csv", s.Path("got.csv"), "--timeout", "4"}, &rx, &received);
  ASSERT_GT(port, 0);
  const std::string udp = "127.0.0.1:" + std::to_string(port);
  EXPECT_EQ(RunCli(s, {"run", "--landmarks", csv, "--udp", udp, "--quiet"}).status, 0);
  EXPECT_EQ(RunCli(s, {"run", "--landmarks", csv, "--rig", s.Path("rig2/rig.json"), "--udp", udp,
                       "--quiet"})
                .status,
            0);
  rx.join();
  EXPECT_EQ(received.status, 0) << received.err;
  std::size_t rows1 = 0, rows2 = 0;
  ExpectWholeCsv(s.Path("got.csv"), &rows1);
  ExpectWholeCsv(s.Path("got-2.csv"), &rows2);
  EXPECT_GT(rows1, 20u);
  EXPECT_GT(rows2, 20u);
  EXPECT_FALSE(Has(ReadText(s.Path("got.csv")), "renamed_muscle"));
  EXPECT_TRUE(Has(ReadText(s.Path("got-2.csv")), "renamed_muscle"));

  // VMC: a blend name with an escape sequence and a newline, then 200 garbage datagrams.
  const int vmc_port = StartReceiver(
      s, {"receive", "--port", "0", "--protocol", "vmc", "--timeout", "2"}, &rx, &received);
  ASSERT_GT(vmc_port, 0);
  std::string blend = OscString("/VMC/Ext/Blend/Val") + OscString(",sf") +
                      OscString("A\x1b]0;owned\x07\nmyoface: fake line");
  blend += std::string("\x3f\x80\x00\x00", 4);  // 1.0f big-endian
  SendUdp(vmc_port, blend);
  for (int i = 0; i < 200; ++i) SendUdp(vmc_port, "garbage" + std::to_string(i) + "!");
  rx.join();
  const std::string out = ReadText(s.Path("rx.out"));
  EXPECT_TRUE(Has(out, "A\\x1b]0;owned\\x07\\x0amyoface: fake line")) << out;
  EXPECT_FALSE(Has(out, "\x1b")) << "a raw escape reached the terminal";
  const std::string err = ReadText(s.Path("rx.err"));
  const std::size_t lines = static_cast<std::size_t>(std::count(err.begin(), err.end(), '\n'));
  EXPECT_LT(lines, 30u) << err;
  EXPECT_TRUE(Has(err, "similar lines left out")) << err;
  EXPECT_TRUE(Has(err, "200 rejected") || Has(err, "201 datagrams")) << err;
}

// Each stop signal at random moments of a run from a landmark file (start-up, the first
// frames, the middle): every file left is whole (CSV rows all complete, the FAP header
// count equal to the frames it holds), and the status is 128 + signal or, when the run
// was already done, 0. The seed is printed so a failure can be replayed
// (MYOFACE_SIGNAL_SEED).
TEST(CliRobustness, SignalsAtRandomMomentsLeaveEveryFileWhole) {
#if defined(MYOFACE_TEST_EMULATED)
  // The "handlers are installed" probe reads SigCgt in /proc/PID/status; under qemu-user
  // that is qemu's own set (it catches every signal), so the signal can arrive before the
  // program's handlers exist and the default action ends it. Natively this test runs.
  GTEST_SKIP() << "under an emulator the signal-handler probe sees the emulator's handlers";
#endif
  Scratch s;
  const std::string csv = NeutralCsv(s, 3000);
  const char* env = std::getenv("MYOFACE_SIGNAL_SEED");
  unsigned seed = env ? static_cast<unsigned>(std::strtoul(env, nullptr, 10))
                      : static_cast<unsigned>(::time(nullptr));
  std::printf("[ info ] MYOFACE_SIGNAL_SEED=%u\n", seed);
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGALRM}) {
    for (int round = 0; round < 3; ++round) {
      seed = seed * 1103515245u + 12345u;
      const double after = 0.05 + (seed >> 8) % 1500 / 1000.0;  // 0.05 .. 1.55 s
      SpawnOptions opt;
      opt.delay_from_handlers = true;  // before that, any program dies of the signal
      opt.signal = sig;
      opt.signal_after_s = after;
      opt.timeout_s = 60;
      const std::string record = s.Path("r.csv"), fap = s.Path("f.fap"), lm = s.Path("l.csv");
      for (const std::string& p : {record, fap, lm}) std::remove(p.c_str());
      const Outcome o =
          RunCli(s,
                 {"run", "--landmarks", csv, "--threads", round % 2 ? "2" : "1", "--record", record,
                  "--fap", fap, "--record-landmarks", lm, "--realtime", "--fps", "240", "--quiet"},
                 opt);
      EXPECT_FALSE(o.signalled) << "signal " << sig << " at " << after << " s";
      EXPECT_TRUE(o.status == ExitFor(sig) || o.status == 0)
          << "signal " << sig << " at " << after << " s: status " << o.status << " " << o.err;
      std::size_t rows = 0, frames = 0, lm_rows = 0;
      if (Exists(record)) ExpectWholeCsv(record, &rows);
      if (Exists(lm)) ExpectWholeCsv(lm, &lm_rows);
      if (Exists(fap)) ExpectWholeFap(fap, &frames);
      if (Exists(record) && Exists(fap)) {
        EXPECT_EQ(rows, frames) << "signal " << sig << " at " << after;
      }
    }
  }
}

}  // namespace
}  // namespace myoface
