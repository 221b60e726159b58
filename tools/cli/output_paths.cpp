#include "output_paths.h"

#include <cstdio>

#include <climits>
#include <cstdlib>

#include "myoface/runtime/whole_file.h"

namespace myoface::cli {
namespace {

// The path with its directory resolved (the file itself need not exist yet).
std::string Resolved(const std::string& path) {
  char buf[PATH_MAX];
  if (::realpath(path.c_str(), buf) != nullptr) return buf;
  const std::size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  if (::realpath(dir.c_str(), buf) != nullptr) return std::string(buf) + "/" + base;
  return path;
}

bool Compared(const NamedPath& p) { return !p.second.empty() && p.second != "-"; }

}  // namespace

Status CheckOutputPaths(const std::vector<NamedPath>& inputs,
                        const std::vector<NamedPath>& outputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const NamedPath& out = outputs[i];
    if (!Compared(out)) continue;
    for (const NamedPath& in : inputs) {
      if (Compared(in) &&
          (SameFile(in.second, out.second) || Resolved(in.second) == Resolved(out.second))) {
        return Status::Error(StatusCode::kInvalidArgument,
                             "%s %s is the input %s %s: refusing to overwrite an input", out.first,
                             out.second.c_str(), in.first, in.second.c_str());
      }
    }
    for (std::size_t j = 0; j < i; ++j) {
      const NamedPath& other = outputs[j];
      if (Compared(other) &&
          (SameFile(other.second, out.second) || Resolved(other.second) == Resolved(out.second))) {
        return Status::Error(StatusCode::kInvalidArgument, "%s and %s name the same file %s",
                             other.first, out.first, out.second.c_str());
      }
    }
  }
  return Status::Ok();
}

bool OutputPathsOk(const char* command, const std::vector<NamedPath>& inputs,
                   const std::vector<NamedPath>& outputs) {
  const Status st = CheckOutputPaths(inputs, outputs);
  if (!st.ok()) std::fprintf(stderr, "%s: %s\n", command, st.message());
  return st.ok();
}

}  // namespace myoface::cli
