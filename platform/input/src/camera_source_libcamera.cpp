// Camera frame source on libcamera. The only file that includes libcamera headers.
//
// Life of a frame: Open() allocates `buffer_count` FrameBuffers once (FrameBufferAllocator),
// maps plane 0 of each once, and creates one Request per buffer, all queued. libcamera's
// thread signals requestCompleted -> FrameRecycler::OnCompleted(slot). Next() takes the
// newest completed slot, re-queues the others with Request::reuse(ReuseBuffers), and
// returns a GrayView straight into the mapped Y plane (or the scratch buffer for packed
// formats, see camera_frame.h).
#include <sys/mman.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>

#include <libcamera/libcamera.h>

#include "myoface/platform/input/camera_frame.h"
#include "myoface/platform/input/camera_source.h"
#include "myoface/platform/input/frame_recycler.h"

namespace myoface::platform {
namespace {

using libcamera::PixelFormat;
namespace formats = libcamera::formats;

CameraPixelLayout LayoutOf(const PixelFormat& f) {
  if (f == formats::R8) return CameraPixelLayout::kY8;
  if (f == formats::NV12 || f == formats::NV21 || f == formats::NV16 || f == formats::NV61 ||
      f == formats::NV24 || f == formats::NV42 || f == formats::YUV420 || f == formats::YVU420 ||
      f == formats::YUV422 || f == formats::YVU422 || f == formats::YUV444 ||
      f == formats::YVU444) {
    return CameraPixelLayout::kYuvPlanar;
  }
  if (f == formats::YUYV || f == formats::YVYU) return CameraPixelLayout::kYuyv;
  if (f == formats::UYVY || f == formats::VYUY) return CameraPixelLayout::kUyvy;
  if (f == formats::RGB888) return CameraPixelLayout::kBgr24;
  if (f == formats::BGR888) return CameraPixelLayout::kRgb24;
  if (f == formats::XRGB8888 || f == formats::ARGB8888) return CameraPixelLayout::kBgrx32;
  if (f == formats::XBGR8888 || f == formats::ABGR8888) return CameraPixelLayout::kRgbx32;
  return CameraPixelLayout::kUnsupported;
}

// Formats in order of preference: Y planes first (zero copy), then packed YUV (cheap), RGB.
const PixelFormat kPreferred[] = {
    formats::NV12, formats::YUV420,   formats::NV21,     formats::YVU420, formats::R8,
    formats::NV16, formats::YUV422,   formats::YUYV,     formats::UYVY,   formats::YVYU,
    formats::VYUY, formats::XRGB8888, formats::XBGR8888, formats::RGB888, formats::BGR888,
};

std::string CameraList(const std::vector<std::shared_ptr<libcamera::Camera>>& cameras) {
  std::string s;
  for (size_t i = 0; i < cameras.size(); ++i) {
    s += (i ? ", " : "") + std::to_string(i) + ": " + cameras[i]->id();
  }
  return s.empty() ? std::string("none") : s;
}

class LibcameraSource final : public FrameSource {
 public:
  explicit LibcameraSource(const CameraSourceOptions& options) : options_(options) {
    describe_ = "camera (not open)";
  }
  ~LibcameraSource() override { Close(); }

  Status Open() override;
  FrameResult Next(GrayView* view, Status* why) override;
  void Close() override;
  const char* Describe() const override { return describe_.c_str(); }
  bool live() const override { return true; }
  uint64_t dropped_frames() const override { return recycler_.dropped(); }

 private:
  Status Configure();
  Status AllocateAndMap();
  void OnRequestCompleted(libcamera::Request* request);
  void OnCameraRemoved(std::shared_ptr<libcamera::Camera> camera);
  void OnDisconnected();
  void Requeue(int slot);

  struct Mapping {
    void* base = MAP_FAILED;
    size_t length = 0;
    const uint8_t* plane0 = nullptr;
    size_t plane0_bytes = 0;
  };

  CameraSourceOptions options_;
  std::string describe_;
  std::unique_ptr<libcamera::CameraManager> manager_;
  std::shared_ptr<libcamera::Camera> camera_;
  bool acquired_ = false;
  bool started_ = false;
  std::unique_ptr<libcamera::CameraConfiguration> config_;
  libcamera::Stream* stream_ = nullptr;
  std::unique_ptr<libcamera::FrameBufferAllocator> allocator_;
  std::vector<std::unique_ptr<libcamera::Request>> requests_;
  std::vector<Mapping> maps_;
  std::vector<uint8_t> scratch_;
  CameraFrameLayout layout_;
  FrameRecycler recycler_;
  // Written by libcamera's thread before OnCompleted() (whose mutex orders them for Next()).
  uint64_t slot_timestamp_ns_[kMaxCameraBuffers] = {};
  uint32_t slot_sequence_[kMaxCameraBuffers] = {};
  std::atomic<bool> removed_{false};
};

Status LibcameraSource::Open() {
  Close();
  removed_ = false;
  manager_ = std::make_unique<libcamera::CameraManager>();
  if (const int rc = manager_->start(); rc < 0) {
    manager_.reset();
    return Status::Error(StatusCode::kUnavailable, "libcamera CameraManager failed to start: %s",
                         std::strerror(-rc));
  }
  const auto cameras = manager_->cameras();
  if (cameras.empty()) {
    Close();
    return Status::Error(StatusCode::kNotFound,
                         "libcamera sees no cameras (check the cable/USB, `cam -l`, and access "
                         "to /dev/video* and /dev/media*)");
  }
  if (!options_.camera_id.empty()) {
    camera_ = manager_->get(options_.camera_id);
    if (!camera_) {
      const std::string list = CameraList(cameras);
      Close();
      return Status::Error(StatusCode::kNotFound, "no camera with id '%s'; libcamera sees: %s",
                           options_.camera_id.c_str(), list.c_str());
    }
  } else {
    if (options_.camera_index < 0 || options_.camera_index >= static_cast<int>(cameras.size())) {
      const std::string list = CameraList(cameras);
      Close();
      return Status::Error(StatusCode::kNotFound, "no camera number %d; libcamera sees: %s",
                           options_.camera_index, list.c_str());
    }
    camera_ = cameras[static_cast<size_t>(options_.camera_index)];
  }
  if (const int rc = camera_->acquire(); rc < 0) {
    const std::string id = camera_->id();
    Close();
    return Status::Error(StatusCode::kUnavailable, "camera %s cannot be acquired: %s", id.c_str(),
                         rc == -EBUSY ? "it is in use by another process" : std::strerror(-rc));
  }
  acquired_ = true;
  manager_->cameraRemoved.connect(this, &LibcameraSource::OnCameraRemoved);
  camera_->disconnected.connect(this, &LibcameraSource::OnDisconnected);
  Status st = Configure();
  if (st.ok()) st = AllocateAndMap();
  if (!st.ok()) {
    Close();
    return st;
  }
  camera_->requestCompleted.connect(this, &LibcameraSource::OnRequestCompleted);
  libcamera::ControlList controls;
  if (options_.fps > 0) {
    const int64_t frame_us = static_cast<int64_t>(1e6 / options_.fps + 0.5);
    const int64_t limits[2] = {frame_us, frame_us};
    controls.set(libcamera::controls::FrameDurationLimits,
                 libcamera::Span<const int64_t, 2>(limits));
  }
  if (const int rc = camera_->start(&controls); rc < 0) {
    const std::string id = camera_->id();
    Close();
    return Status::Error(StatusCode::kUnavailable, "camera %s failed to start: %s", id.c_str(),
                         std::strerror(-rc));
  }
  started_ = true;
  for (auto& request : requests_) {
    if (const int rc = camera_->queueRequest(request.get()); rc < 0) {
      Close();
      return Status::Error(StatusCode::kUnavailable, "camera: queueing a request failed: %s",
                           std::strerror(-rc));
    }
  }
  return Status::Ok();
}

Status LibcameraSource::Configure() {
  config_ = camera_->generateConfiguration({libcamera::StreamRole::Viewfinder});
  if (!config_ || config_->empty()) {
    return Status::Error(StatusCode::kUnavailable, "camera %s offers no viewfinder stream",
                         camera_->id().c_str());
  }
  libcamera::StreamConfiguration& cfg = config_->at(0);
  const auto offered = cfg.formats().pixelformats();
  PixelFormat chosen;
  for (const PixelFormat& f : kPreferred) {
    if (std::find(offered.begin(), offered.end(), f) != offered.end()) {
      chosen = f;
      break;
    }
  }
  if (!chosen.isValid()) {
    std::string list;
    for (const auto& f : offered) list += (list.empty() ? "" : " ") + f.toString();
    return Status::Error(StatusCode::kUnavailable,
                         "camera %s offers no format myoface can read as gray (offered: %s)",
                         camera_->id().c_str(), list.c_str());
  }
  cfg.pixelFormat = chosen;
  cfg.size = libcamera::Size(static_cast<unsigned>(options_.width),
                             static_cast<unsigned>(options_.height));
  cfg.bufferCount = static_cast<unsigned>(std::clamp(options_.buffer_count, 1, kMaxCameraBuffers));
  const auto validation = config_->validate();
  if (validation == libcamera::CameraConfiguration::Invalid) {
    return Status::Error(StatusCode::kUnavailable, "camera %s rejects %s %dx%d",
                         camera_->id().c_str(), chosen.toString().c_str(), options_.width,
                         options_.height);
  }
  layout_.layout = LayoutOf(cfg.pixelFormat);  // validate() may have changed the format
  layout_.width = static_cast<int>(cfg.size.width);
  layout_.height = static_cast<int>(cfg.size.height);
  layout_.stride_bytes = static_cast<int>(cfg.stride);
  if (layout_.stride_bytes == 0)
    layout_.stride_bytes = layout_.width * BytesPerPixel(layout_.layout);
  if (Status st = ValidateCameraLayout(layout_, options_.max_width, options_.max_height);
      !st.ok()) {
    return Status::Error(st.code(), "camera %s (%s): %s", camera_->id().c_str(),
                         cfg.toString().c_str(), st.message());
  }
  if (const int rc = camera_->configure(config_.get()); rc < 0) {
    return Status::Error(StatusCode::kUnavailable, "camera %s: configure(%s) failed: %s",
                         camera_->id().c_str(), cfg.toString().c_str(), std::strerror(-rc));
  }
  stream_ = cfg.stream();
  scratch_.assign(ScratchBytes(layout_), 0);
  describe_ = "camera " + camera_->id() + " " + cfg.toString() +
              (validation == libcamera::CameraConfiguration::Adjusted ? " (adjusted)" : "") +
              (IsZeroCopy(layout_.layout) ? " zero-copy Y plane" : " converted to gray");
  return Status::Ok();
}

Status LibcameraSource::AllocateAndMap() {
  allocator_ = std::make_unique<libcamera::FrameBufferAllocator>(camera_);
  const int count = allocator_->allocate(stream_);
  if (count <= 0) {
    return Status::Error(StatusCode::kOutOfMemory, "camera %s: buffer allocation failed (%d)",
                         camera_->id().c_str(), count);
  }
  const auto& buffers = allocator_->buffers(stream_);
  const int used = std::min<int>(static_cast<int>(buffers.size()), kMaxCameraBuffers);
  maps_.assign(static_cast<size_t>(used), Mapping{});
  for (int i = 0; i < used; ++i) {
    libcamera::FrameBuffer* buffer = buffers[static_cast<size_t>(i)].get();
    const libcamera::FrameBuffer::Plane& plane = buffer->planes()[0];
    Mapping& map = maps_[static_cast<size_t>(i)];
    // Map from the start of the dmabuf so the mapping offset is page aligned.
    map.length = static_cast<size_t>(plane.offset) + plane.length;
    map.base = ::mmap(nullptr, map.length, PROT_READ, MAP_SHARED, plane.fd.get(), 0);
    if (map.base == MAP_FAILED) {
      return Status::Error(StatusCode::kIoError, "camera %s: mmap of buffer %d failed: %s",
                           camera_->id().c_str(), i, std::strerror(errno));
    }
    map.plane0 = static_cast<const uint8_t*>(map.base) + plane.offset;
    map.plane0_bytes = plane.length;
    std::unique_ptr<libcamera::Request> request = camera_->createRequest(static_cast<uint64_t>(i));
    if (!request || request->addBuffer(stream_, buffer) < 0) {
      return Status::Error(StatusCode::kUnavailable, "camera %s: cannot create request %d",
                           camera_->id().c_str(), i);
    }
    requests_.push_back(std::move(request));
  }
  return recycler_.Init(used);
}

void LibcameraSource::OnRequestCompleted(libcamera::Request* request) {
  if (request->status() == libcamera::Request::RequestCancelled) return;  // stop() in progress
  const int slot = static_cast<int>(request->cookie());
  if (slot < 0 || slot >= kMaxCameraBuffers) return;
  const libcamera::FrameBuffer* buffer = request->findBuffer(stream_);
  const bool ok =
      buffer != nullptr && buffer->metadata().status == libcamera::FrameMetadata::FrameSuccess;
  if (buffer != nullptr) {
    slot_timestamp_ns_[slot] = buffer->metadata().timestamp;
    slot_sequence_[slot] = buffer->metadata().sequence;
  }
  recycler_.OnCompleted(slot, slot_sequence_[slot], ok);
}

void LibcameraSource::OnCameraRemoved(std::shared_ptr<libcamera::Camera> camera) {
  if (camera == camera_) OnDisconnected();
}

void LibcameraSource::OnDisconnected() {
  removed_ = true;
  recycler_.OnRemoved();
}

void LibcameraSource::Requeue(int slot) {
  if (removed_ || !started_ || slot < 0 || slot >= static_cast<int>(requests_.size())) return;
  libcamera::Request* request = requests_[static_cast<size_t>(slot)].get();
  request->reuse(libcamera::Request::ReuseBuffers);
  camera_->queueRequest(request);
}

FrameResult LibcameraSource::Next(GrayView* view, Status* why) {
  if (!started_) {
    if (why) *why = Status::Error(StatusCode::kInvalidArgument, "camera source is not open");
    return FrameResult::kFatal;
  }
  int slot = -1;
  int requeue[kMaxCameraBuffers];
  int requeue_count = 0;
  const FrameRecycler::Wait wait =
      recycler_.Acquire(options_.timeout_ms, &slot, requeue, &requeue_count);
  for (int i = 0; i < requeue_count; ++i) Requeue(requeue[i]);
  if (wait == FrameRecycler::Wait::kRemoved || removed_) {
    if (why) {
      *why = Status::Error(StatusCode::kUnavailable,
                           "camera %s was removed (unplugged?) while streaming",
                           camera_ ? camera_->id().c_str() : "?");
    }
    return FrameResult::kFatal;
  }
  if (wait == FrameRecycler::Wait::kTimeout) {
    if (why) {
      *why = Status::Error(StatusCode::kUnavailable, "camera: no frame within %d ms",
                           options_.timeout_ms);
    }
    return FrameResult::kRetry;
  }
  const Mapping& map = maps_[static_cast<size_t>(slot)];
  Status st = GrayFromCameraPlane(layout_, map.plane0, map.plane0_bytes, scratch_.data(),
                                  scratch_.size(), view);
  if (!st.ok()) {
    if (why) *why = st;
    return FrameResult::kSkipped;
  }
  view->frame = slot_sequence_[slot];
  view->time_s = static_cast<double>(slot_timestamp_ns_[slot]) * 1e-9;
  return FrameResult::kFrame;
}

void LibcameraSource::Close() {
  if (camera_) {
    if (started_) camera_->stop();  // completes every queued request as cancelled
    started_ = false;
    camera_->requestCompleted.disconnect(this);
    camera_->disconnected.disconnect(this);
  }
  if (manager_) manager_->cameraRemoved.disconnect(this);
  recycler_.ReleaseHeld();
  requests_.clear();
  for (Mapping& map : maps_) {
    if (map.base != MAP_FAILED) ::munmap(map.base, map.length);
  }
  maps_.clear();
  if (allocator_ && stream_) allocator_->free(stream_);
  allocator_.reset();
  stream_ = nullptr;
  config_.reset();
  if (camera_ && acquired_) camera_->release();
  acquired_ = false;
  camera_.reset();
  if (manager_) manager_->stop();
  manager_.reset();
}

}  // namespace

std::unique_ptr<FrameSource> MakeCameraSource(const CameraSourceOptions& options) {
  return std::make_unique<LibcameraSource>(options);
}

bool CameraSupportBuiltIn() { return true; }

Status ListCameras(std::vector<CameraInfo>* out) {
  out->clear();
  libcamera::CameraManager manager;
  if (const int rc = manager.start(); rc < 0) {
    return Status::Error(StatusCode::kUnavailable, "libcamera CameraManager failed to start: %s",
                         std::strerror(-rc));
  }
  const auto cameras = manager.cameras();
  for (size_t i = 0; i < cameras.size(); ++i) {
    const auto& camera = cameras[i];
    CameraInfo info;
    info.index = static_cast<int>(i);
    info.id = camera->id();
    if (auto model = camera->properties().get(libcamera::properties::Model)) info.model = *model;
    auto config = camera->generateConfiguration({libcamera::StreamRole::Viewfinder});
    if (config && !config->empty()) {
      const libcamera::StreamFormats& stream_formats = config->at(0).formats();
      for (const PixelFormat& f : stream_formats.pixelformats()) {
        CameraFormatInfo fmt;
        fmt.pixel_format = f.toString();
        fmt.usable = LayoutOf(f) != CameraPixelLayout::kUnsupported;
        for (const libcamera::Size& s : stream_formats.sizes(f)) fmt.sizes.push_back(s.toString());
        if (fmt.sizes.empty()) fmt.sizes.push_back(stream_formats.range(f).toString());
        info.formats.push_back(std::move(fmt));
      }
    }
    out->push_back(std::move(info));
  }
  manager.stop();
  return Status::Ok();
}

}  // namespace myoface::platform
