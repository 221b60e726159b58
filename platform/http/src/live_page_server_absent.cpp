// LivePageServer in a build without the live page (MYOFACE_WITH_HTTP=OFF: no
// libwebsockets / npm on the build machine): Start() says so, everything else is inert.
#include "myoface/platform/http/live_page_server.h"

namespace myoface::http {

struct LivePageServer::Impl {};

LivePageServer::LivePageServer() = default;
LivePageServer::~LivePageServer() = default;

Status LivePageServer::Start(const LivePageOptions&, const LivePageRig&) {
  return Status::Error(StatusCode::kUnavailable,
                       "http: this build has no live page (built with MYOFACE_WITH_HTTP=OFF)");
}
bool LivePageServer::Publish(const LiveSnapshot&, const GrayView*, const float*) { return false; }
void LivePageServer::Stop() {}
int LivePageServer::port() const { return 0; }
uint64_t LivePageServer::messages_sent() const { return 0; }
uint64_t LivePageServer::clients_refused() const { return 0; }

bool LivePageSupportBuiltIn() { return false; }

}  // namespace myoface::http
