#include "myoface/platform/sinks/udp_stream_sink.h"

#include <cstdio>

namespace myoface::sinks {

UdpStreamSink::UdpStreamSink() = default;
UdpStreamSink::~UdpStreamSink() = default;

Status UdpStreamSink::Init(const UdpSinkConfig& config, const StreamNames& names,
                           SendErrorLog* log) {
  encoder_ = CreateEncoder(config.protocol);
  if (encoder_ == nullptr) return Status::Error(StatusCode::kInvalidArgument, "unknown protocol");
  MYOFACE_RETURN_IF_ERROR(encoder_->Init(names, config.encoder));
  if (batch_ == nullptr) batch_ = std::make_unique<DatagramBatch>();
  batch_->Clear();
  MYOFACE_RETURN_IF_ERROR(sender_.Open(config.destination, log));
  config_ = config;
  config_.destination = sender_.destination();
  frames_ = 0;
  nonfinite_replaced_ = 0;
  std::snprintf(name_, sizeof name_, "udp %s (%s)", sender_.destination(),
                ProtocolName(config_.protocol));
  return Status::Ok();
}

Status UdpStreamSink::Send(const StreamFrame& frame) {
  if (encoder_ == nullptr)
    return Status::Error(StatusCode::kInternal, "UdpStreamSink::Send before Init");
  MYOFACE_RETURN_IF_ERROR(encoder_->Encode(frame, batch_.get()));
  for (int i = 0; i < batch_->count; ++i) sender_.Send(batch_->data[i], batch_->size[i]);
  ++frames_;
  nonfinite_replaced_ += static_cast<uint64_t>(batch_->nonfinite_replaced);
  return Status::Ok();
}

SinkCounters UdpStreamSink::counters() const {
  SinkCounters c;
  c.frames = frames_;
  c.units = sender_.stats().datagrams_sent;
  c.errors = sender_.stats().total_errors();
  return c;
}

void UdpStreamSink::PrintSummary(std::FILE* out) const {
  std::fprintf(out, "%s: %llu frames, %llu datagrams sent, %llu failed\n", name_,
               static_cast<unsigned long long>(frames_),
               static_cast<unsigned long long>(sender_.stats().datagrams_sent),
               static_cast<unsigned long long>(sender_.stats().total_errors()));
}

}  // namespace myoface::sinks
