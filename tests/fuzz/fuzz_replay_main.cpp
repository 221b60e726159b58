// A main() for the fuzz targets in ordinary (non-libFuzzer) builds: runs every file named
// on the command line (directories: every file in them, sorted) through
// LLVMFuzzerTestOneInput once. CTest uses it to replay the seed corpora and the
// regression inputs in every build, with whatever compiler and sanitizers that build
// has, so a fixed crash stays fixed even where libFuzzer is unavailable.
#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

// The project builds with _FILE_OFFSET_BITS=64 (top-level CMakeLists.txt): on 32-bit
// targets without it readdir() fails with EOVERFLOW on filesystems with 64-bit inode
// numbers and a corpus directory reads as empty (seen on armhf under qemu-arm in CI).
static_assert(sizeof(ino_t) == 8 && sizeof(off_t) == 8, "build without large-file support");

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size);

namespace {

void Collect(const std::string& path, std::vector<std::string>* files) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    std::fprintf(stderr, "fuzz replay: no such file or directory: %s\n", path.c_str());
    return;
  }
  if (!S_ISDIR(st.st_mode)) {
    files->push_back(path);
    return;
  }
  std::vector<std::string> entries;
  DIR* dir = opendir(path.c_str());
  if (dir == nullptr) {
    std::fprintf(stderr, "fuzz replay: cannot open directory %s: %s\n", path.c_str(),
                 std::strerror(errno));
    return;
  }
  errno = 0;  // readdir() returns NULL at the end and on error; errno tells them apart
  while (const dirent* e = readdir(dir)) {
    const std::string name = e->d_name;
    if (name != "." && name != "..") entries.push_back(path + "/" + name);
    errno = 0;
  }
  if (errno != 0) {
    std::fprintf(stderr, "fuzz replay: cannot list directory %s: %s\n", path.c_str(),
                 std::strerror(errno));
  }
  closedir(dir);
  std::sort(entries.begin(), entries.end());
  for (const std::string& e : entries) Collect(e, files);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) Collect(argv[i], &files);
  if (files.empty()) {
    std::fprintf(stderr, "usage: %s FILE_OR_DIR... (no input files found)\n", argv[0]);
    return 2;
  }
  for (const std::string& file : files) {
    std::ifstream in(file, std::ios::binary);
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
    std::printf("%s (%zu bytes)\n", file.c_str(), bytes.size());
    std::fflush(stdout);
    LLVMFuzzerTestOneInput(bytes.empty() ? nullptr : bytes.data(), bytes.size());
  }
  std::printf("replayed %zu inputs\n", files.size());
  return 0;
}
