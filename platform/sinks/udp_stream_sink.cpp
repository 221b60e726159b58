#include "myoface/platform/sinks/udp_stream_sink.h"

namespace myoface::sinks {

UdpStreamSink::UdpStreamSink() = default;
UdpStreamSink::~UdpStreamSink() = default;

Status UdpStreamSink::Init(const UdpSinkConfig& config, const StreamNames& names, SendErrorLog* log) {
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
  return Status::Ok();
}

Status UdpStreamSink::Send(const StreamFrame& frame) {
  if (encoder_ == nullptr) return Status::Error(StatusCode::kInternal, "UdpStreamSink::Send before Init");
  MYOFACE_RETURN_IF_ERROR(encoder_->Encode(frame, batch_.get()));
  for (int i = 0; i < batch_->count; ++i) sender_.Send(batch_->data[i], batch_->size[i]);
  ++frames_;
  nonfinite_replaced_ += static_cast<uint64_t>(batch_->nonfinite_replaced);
  return Status::Ok();
}

}  // namespace myoface::sinks
