#pragma once
// Helpers for the platform tests: scratch files under the gtest temp dir, running ffmpeg
// (found at configure time), reading whole files.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace myoface::test {

/// A fresh directory for one test (removed content is not needed: names are unique per pid).
inline std::string ScratchDir(const std::string& name) {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string dir = ::testing::TempDir() + "myoface_" + std::to_string(::getpid()) + "_" +
                    (info ? std::string(info->test_suite_name()) + "_" + info->name() : "x") + "_" +
                    name;
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
  return dir;
}

inline bool HaveFfmpeg() { return std::string(MYOFACE_FFMPEG).size() > 0; }

/// Runs ffmpeg quietly with `args`; returns true on exit status 0.
inline bool Ffmpeg(const std::string& args) {
  const std::string cmd = std::string(MYOFACE_FFMPEG) + " -nostdin -loglevel error -y " + args;
  return std::system(cmd.c_str()) == 0;
}

inline std::vector<uint8_t> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline void WriteBytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

inline void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

inline bool FileExists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

/// The astronaut photograph from python3-skimage.
inline const char* AstronautPath() {
  return "/usr/lib/python3/dist-packages/skimage/data/astronaut.png";
}

}  // namespace myoface::test
