#include "fuzz_input_file.h"

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace myoface::fuzz {
namespace {

std::string* g_dir = nullptr;

void RemoveScratchDir() {
  if (g_dir == nullptr) return;
  // Only files this helper created live here (a flat directory): unlink them, then it.
  if (DIR* dir = opendir(g_dir->c_str())) {
    while (const dirent* entry = readdir(dir)) {
      const std::string name = entry->d_name;
      if (name == "." || name == "..") continue;
      unlink((*g_dir + "/" + name).c_str());
    }
    closedir(dir);
  }
  rmdir(g_dir->c_str());
}

}  // namespace

const std::string& ScratchDir() {
  if (g_dir != nullptr) return *g_dir;
  struct stat st {};
  std::string base = "/dev/shm";
  if (stat(base.c_str(), &st) != 0 || !S_ISDIR(st.st_mode) || access(base.c_str(), W_OK) != 0) {
    const char* tmp = std::getenv("TMPDIR");
    base = (tmp != nullptr && tmp[0] != '\0') ? tmp : "/tmp";
  }
  std::string pattern = base + "/myoface-fuzz-XXXXXX";
  if (mkdtemp(pattern.data()) == nullptr) {
    std::perror("fuzz: mkdtemp");
    std::abort();
  }
  g_dir = new std::string(pattern);  // lives until exit (atexit handler below uses it)
  std::atexit(RemoveScratchDir);
  return *g_dir;
}

std::string WriteInputFile(const char* name, const uint8_t* data, std::size_t size) {
  std::string path = ScratchDir() + "/" + name;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    std::perror(path.c_str());
    std::abort();
  }
  if (size > 0 && std::fwrite(data, 1, size, f) != size) {
    std::perror(path.c_str());
    std::abort();
  }
  if (std::fclose(f) != 0) {
    std::perror(path.c_str());
    std::abort();
  }
  return path;
}

}  // namespace myoface::fuzz
