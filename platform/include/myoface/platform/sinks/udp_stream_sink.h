#pragma once
// UdpStreamSink: one `--udp HOST:PORT --protocol P` destination of `myoface run`:
// an encoder, its preallocated DatagramBatch and a UdpSender. Init allocates; Send per
// frame does not, and network errors never come back as failures (they are counted).
#include <cstdint>
#include <memory>

#include "myoface/platform/sinks/datagram_batch.h"
#include "myoface/platform/sinks/frame_encoder.h"
#include "myoface/platform/sinks/udp_sender.h"
#include "myoface/runtime/frame_sink.h"

namespace myoface::sinks {

/// Configuration of one destination.
struct UdpSinkConfig {
  Protocol protocol = Protocol::kMyoface;
  const char* destination = "127.0.0.1:9000";  ///< "host:port" or "[v6]:port".
  EncoderOptions encoder;
};

/// One streaming destination.
class UdpStreamSink final : public FrameSink {
 public:
  UdpStreamSink();
  ~UdpStreamSink();
  UdpStreamSink(const UdpStreamSink&) = delete;
  UdpStreamSink& operator=(const UdpStreamSink&) = delete;

  /// Creates the encoder, checks the names, resolves and opens the destination.
  /// `log` (may be null: silent) must outlive the sink; several sinks may share one.
  Status Init(const UdpSinkConfig& config, const StreamNames& names, SendErrorLog* log);
  /// Encodes and sends one frame. Fails only when the frame does not fit the names given
  /// at Init (a caller bug); send errors are counted in stats().
  Status Send(const StreamFrame& frame);

  // FrameSink: Send() per frame; its name is "udp DEST (PROTOCOL)".
  const char* name() const override { return name_; }
  SinkKind kind() const override { return SinkKind::kNetwork; }
  Status Consume(const StreamFrame& frame) override { return Send(frame); }
  SinkCounters counters() const override;
  void PrintSummary(std::FILE* out) const override;

  const SendStats& stats() const { return sender_.stats(); }
  /// Frames encoded and handed to the socket.
  uint64_t frames() const { return frames_; }
  /// Non-finite values replaced by 0 so far.
  uint64_t nonfinite_replaced() const { return nonfinite_replaced_; }
  Protocol protocol() const { return config_.protocol; }
  const char* destination() const { return sender_.destination(); }
  /// The last frame's datagrams (for tests and tools).
  const DatagramBatch& last_batch() const { return *batch_; }

 private:
  UdpSinkConfig config_;
  std::unique_ptr<FrameEncoder> encoder_;
  std::unique_ptr<DatagramBatch> batch_;
  UdpSender sender_;
  uint64_t frames_ = 0;
  uint64_t nonfinite_replaced_ = 0;
  char name_[320] = "udp";  // "udp " + the destination (at most 279 bytes) + " (protocol)"
};

}  // namespace myoface::sinks
