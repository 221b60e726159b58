// LoadRigFile / LoadRigBlob: rig files for host tools (see rig_file.h).
#include "myoface/rigc/rig_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <new>

#include "myoface/rigc/rig_json.h"
#include "myoface/runtime/rig_compiler.h"
#include "myoface/runtime/rig_loader.h"
#include "myoface/runtime/whole_file.h"

namespace myoface::rigc {
namespace {

// Arena allocations may ask for up to 64-byte alignment (arena.h), so the buffer starts
// on a 64-byte boundary.
constexpr std::align_val_t kArenaAlignment{64};

bool EndsWith(const std::string& s, const char* suffix) {
  const std::string suf(suffix);
  return s.size() >= suf.size() && s.compare(s.size() - suf.size(), suf.size(), suf) == 0;
}

}  // namespace

void LoadedRig::AlignedFree::operator()(unsigned char* p) const {
  ::operator delete[](p, kArenaAlignment);
}

Status ReadFileBytes(const std::string& path, std::vector<uint8_t>* out) {
  int fd = -1;
  std::size_t size = 0;
  MYOFACE_RETURN_IF_ERROR(OpenInputFile(path, /*allow_fifo=*/false, kMaxRigFileBytes, &fd, &size));
  out->resize(size);
  std::size_t got = 0;
  while (got < size) {
    const ssize_t n = ::read(fd, out->data() + got, size - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  if (got != size) {
    out->clear();
    return Status::Error(StatusCode::kIoError, "%s: read %zu of %zu bytes", path.c_str(), got,
                         size);
  }
  return Status::Ok();
}

Status WriteFileBytes(const std::string& path, const void* data, size_t size) {
  // "-" is standard output, as everywhere on the command line (compile -o -).
  if (path == "-") {
    if ((size > 0 && std::fwrite(data, 1, size, stdout) != size) || std::fflush(stdout) != 0)
      return Status::Error(StatusCode::kIoError, "standard output: write failed");
    return Status::Ok();
  }
  return WriteWholeFile(path, data, size);
}

Status LoadRigBlob(std::vector<uint8_t> blob, const std::string& origin, LoadedRig* out) {
  out->rig_ = nullptr;
  out->arena_.reset();
  out->arena_buffer_.reset();
  out->blob_ = std::move(blob);
  out->origin_ = origin;
  size_t bytes = 0;
  Status st = RigArenaBytes(out->blob_.data(), out->blob_.size(), &bytes);
  if (!st.ok()) return Status::Error(st.code(), "%s: %s", origin.c_str(), st.message());
  out->arena_buffer_.reset(static_cast<unsigned char*>(::operator new[](bytes, kArenaAlignment)));
  out->arena_ = std::make_unique<Arena>(out->arena_buffer_.get(), bytes);
  st = LoadRig(out->blob_.data(), out->blob_.size(), out->arena_.get(), &out->rig_);
  if (!st.ok()) {
    out->rig_ = nullptr;
    return Status::Error(st.code(), "%s: %s", origin.c_str(), st.message());
  }
  return Status::Ok();
}

Status LoadRigFile(const std::string& path, LoadedRig* out) {
  bool json = EndsWith(path, ".json");
  std::vector<uint8_t> bytes;
  if (!json && !EndsWith(path, ".myo")) {
    MYOFACE_RETURN_IF_ERROR(ReadFileBytes(path, &bytes));
    size_t i = 0;
    while (i < bytes.size() &&
           (bytes[i] == ' ' || bytes[i] == '\n' || bytes[i] == '\r' || bytes[i] == '\t'))
      ++i;
    json = i < bytes.size() && bytes[i] == '{';
  }
  if (!json) {
    if (bytes.empty()) MYOFACE_RETURN_IF_ERROR(ReadFileBytes(path, &bytes));
    out->source_ = RigSource();
    return LoadRigBlob(std::move(bytes), path, out);
  }
  RigSource source;
  MYOFACE_RETURN_IF_ERROR(LoadRigJson(path, &source));
  std::vector<uint8_t> blob;
  Status st = CompileRig(source, &blob);
  if (!st.ok()) return Status::Error(st.code(), "%s: %s", path.c_str(), st.message());
  MYOFACE_RETURN_IF_ERROR(LoadRigBlob(std::move(blob), path, out));
  out->source_ = std::move(source);
  return Status::Ok();
}

}  // namespace myoface::rigc
