#pragma once
// LivePageSink: the live page (live_page_server.h) as one more FrameSink of the frame
// loop. Consume() turns the frame into the page's fixed-size snapshot and publishes it
// (a try-lock and a copy: never waits, never allocates); the page's buttons come back
// through TakeRequests() as SinkRequest bits.
#include <cstdint>
#include <cstdio>

#include "myoface/platform/http/live_page_server.h"
#include "myoface/runtime/frame_sink.h"

namespace myoface::http {

class LivePageSink final : public FrameSink {
 public:
  /// Starts the server (listening, its thread). `rig`'s arrays must outlive the sink.
  Status Start(const LivePageOptions& options, const LivePageRig& rig);

  const char* name() const override { return "live page"; }
  SinkKind kind() const override { return SinkKind::kView; }
  bool wants_image() const override { return true; }
  Status Consume(const StreamFrame& frame) override;
  Status Close() override;
  SinkCounters counters() const override;
  void PrintSummary(std::FILE* out) const override;
  uint32_t TakeRequests() override;

  /// The address to open, with its token.
  const std::string& url() const { return server_.url(); }
  LivePageServer& server() { return server_; }

 private:
  LivePageServer server_;
  LiveSnapshot snap_;  // filled per frame; the server copies it
  double last_s_ = 0;  // steady clock of the last frame, for the page's fps
  double fps_ = 0;
  uint64_t frames_ = 0;
};

}  // namespace myoface::http
