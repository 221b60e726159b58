#include "sink_test_util.h"

#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

namespace myoface::sinks::test {

StreamNames TestRig::names() const {
  StreamNames n;
  n.rig_name = "test";
  n.num_muscles = kMuscles;
  n.muscle_names = muscles;
  n.num_expressions = kExpressions;
  n.expression_names = expressions;
  n.num_action_units = kAus;
  n.au_numbers = aus;
  return n;
}

FaceState MakeState(const TestRig& rig, int n) {
  FaceState s;
  s.frame = static_cast<uint64_t>(n);
  s.time_s = 0.04 * n + 0.5;
  s.valid = (n % 7) != 3;  // one lost frame in seven
  s.reason = s.valid ? InvalidReason::kNone : InvalidReason::kNoFace;
  s.calibrated = true;
  s.neutral_source = NeutralSource::kCalibrated;
  s.neutral_confidence = 1.0f;
  s.pose.yaw_deg = 10.0f + 0.5f * static_cast<float>(n);
  s.pose.pitch_deg = -4.25f;
  s.pose.roll_deg = 2.0f - 0.125f * static_cast<float>(n);
  s.pose.quat_wxyz[0] = 0.98f;
  s.pose.quat_wxyz[1] = 0.1f;
  s.pose.quat_wxyz[2] = 0.15f;
  s.pose.quat_wxyz[3] = -0.05f;
  s.pose.tx_px = 320.5f + static_cast<float>(n);
  s.pose.ty_px = 240.25f;
  s.pose.scale = 2.5f;
  s.residual_px = 1.75f;
  s.num_muscles = rig.kMuscles;
  for (int i = 0; i < rig.kMuscles; ++i)
    s.contraction[i] = 0.01f * static_cast<float>((i * 37 + n * 11) % 100);
  s.num_expressions = rig.kExpressions;
  for (int i = 0; i < rig.kExpressions; ++i) s.expression_weight[i] = 0.0f;
  s.expression_weight[1] = 0.625f;  // happiness
  s.expression_weight[3] = 0.125f;  // surprise
  s.top_expression = 1;
  s.top_confidence = 0.75f;
  s.num_action_units = rig.kAus;
  for (int i = 0; i < rig.kAus; ++i) {
    s.au_number[i] = rig.aus[i];
    s.au_intensity[i] = 0.05f * static_cast<float>((i * 3 + n) % 20);
  }
  s.eye_closure_left = 0.25f;
  s.eye_closure_right = 0.5f;
  s.jaw_open = 0.375f;
  return s;
}

Landmarks MakeLandmarks(int n, bool with_missing) {
  Landmarks lm;
  lm.count = 68;
  lm.success = true;
  lm.tracked = (n % 2) == 1;
  lm.image_width = 640;
  lm.image_height = 480;
  lm.frame = static_cast<uint64_t>(n);
  lm.time_s = 0.04 * n + 0.5;
  for (int k = 0; k < 68; ++k) {
    lm.x_px[k] = 200.0f + 3.5f * static_cast<float>(k) + 0.25f * static_cast<float>(n);
    lm.y_px[k] = 150.0f + 2.0f * static_cast<float>(k % 17);
    lm.confidence[k] = 0.5f + 0.005f * static_cast<float>(k);
  }
  if (with_missing) {
    lm.x_px[5] = NAN;
    lm.y_px[5] = NAN;
    lm.confidence[5] = 0;
  }
  return lm;
}

uint16_t FreeUdpPort() {
  int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

bool WaitUntilUdpBound(uint16_t port, double timeout_s) {
  char needle[8];
  std::snprintf(needle, sizeof needle, ":%04X", static_cast<unsigned>(port));
  auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < until) {
    for (const char* file : {"/proc/net/udp", "/proc/net/udp6"}) {
      std::ifstream in(file);
      std::string line;
      std::getline(in, line);  // header
      while (std::getline(in, line)) {
        std::istringstream ls(line);
        std::string slot, local;
        ls >> slot >> local;
        if (local.size() >= 5 && local.compare(local.size() - 5, 5, needle) == 0) return true;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

Child::~Child() { Stop(); }

bool Child::Start(const std::vector<std::string>& argv) {
  int out[2], err[2];
  if (::pipe2(out, O_CLOEXEC) != 0 || ::pipe2(err, O_CLOEXEC) != 0) return false;
  pid_ = ::fork();
  if (pid_ < 0) return false;
  if (pid_ == 0) {
    ::dup2(out[1], 1);
    ::dup2(err[1], 2);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execvp(args[0], args.data());
    std::_Exit(127);
  }
  ::close(out[1]);
  ::close(err[1]);
  out_fd_ = out[0];
  err_fd_ = err[0];
  ::fcntl(err_fd_, F_SETFL, O_NONBLOCK);
  return true;
}

void Child::DrainErr() {
  if (err_fd_ < 0) return;
  char buf[4096];
  ssize_t n;
  while ((n = ::read(err_fd_, buf, sizeof buf)) > 0) err_.append(buf, static_cast<size_t>(n));
}

std::vector<std::string> Child::ReadLines(size_t lines, double timeout_s) {
  std::vector<std::string> result;
  auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (true) {
    size_t nl;
    while (result.size() < lines && (nl = out_buf_.find('\n')) != std::string::npos) {
      result.push_back(out_buf_.substr(0, nl));
      out_buf_.erase(0, nl + 1);
    }
    if (result.size() >= lines || out_fd_ < 0) break;
    auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                    until - std::chrono::steady_clock::now())
                    .count();
    if (left <= 0) break;
    pollfd p{out_fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left)) <= 0) break;
    char buf[4096];
    ssize_t n = ::read(out_fd_, buf, sizeof buf);
    if (n <= 0) break;
    out_buf_.append(buf, static_cast<size_t>(n));
  }
  return result;
}

int Child::Wait(double timeout_s) {
  if (pid_ <= 0) return -1;
  auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < until) {
    DrainErr();
    int status = 0;
    pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      pid_ = -1;
      DrainErr();
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  Stop();
  return -1;
}

void Child::Stop() {
  if (pid_ > 0) {
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  DrainErr();
  if (out_fd_ >= 0) ::close(out_fd_);
  if (err_fd_ >= 0) ::close(err_fd_);
  out_fd_ = err_fd_ = -1;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    size_t p = s.find(sep, start);
    if (p == std::string::npos) {
      out.push_back(s.substr(start));
      return out;
    }
    out.push_back(s.substr(start, p - start));
    start = p + 1;
  }
}

std::string TempDir() {
  char tmpl[] = "/tmp/myoface-sinks-XXXXXX";
  const char* d = ::mkdtemp(tmpl);
  return d != nullptr ? std::string(d) : std::string("/tmp");
}

}  // namespace myoface::sinks::test
