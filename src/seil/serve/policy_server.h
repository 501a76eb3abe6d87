#pragma once
// The policy served over a websocket in openpi's convention: on connect a metadata message; then
// each binary msgpack request (messages.h) gets one binary msgpack reply, or a text frame naming
// what was wrong with it; GET /healthz on the same port answers "ok". Any number of clients share
// the one model: requests are decoded and run in arrival order on one worker thread, while a
// network thread keeps every connection moving.
//
// Every resource a client can make the server hold is bounded: a message's size, the number of
// connections, a connection's requests waiting for the model, and the replies it has not read
// (beyond which it is disconnected).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "seil/serve/messages.h"

namespace seil::serve {

class PolicyService;

struct ServerOptions {
  std::string host = "127.0.0.1";
  int port = 8000;                            // 0: a free port, see PolicyServer::port()
  std::size_t max_message_bytes = 16u << 20;  // a larger message closes its connection (code 1009)
  int max_connections = 256;                  // more are refused at the handshake (HTTP 503)
  int max_pending = 4;                        // a connection's requests not yet answered
  std::size_t max_unread_bytes = 1u << 20;    // replies queued to a client that does not read them
  int socket_send_buffer = 64 << 10;          // the kernel's share of those, per connection
  DecodeLimits limits;
};

struct ServerStats {
  int connections = 0;
  std::uint64_t requests = 0, errors = 0;
  // Connections the server closed: refused at the handshake, too many requests unanswered, replies
  // not read.
  std::uint64_t refused = 0, dropped_pending = 0, dropped_unread = 0;
  std::size_t queued_bytes = 0;  // requests waiting for the model
};

class PolicyServer {
 public:
  // Listens at once (throws seil::Error if it cannot); serves from start() to stop().
  PolicyServer(const PolicyService& service, ServerOptions options);
  ~PolicyServer();
  PolicyServer(const PolicyServer&) = delete;
  PolicyServer& operator=(const PolicyServer&) = delete;

  int port() const;
  void start();  // the network and model threads
  void stop();   // closes every connection and joins the threads; safe to call twice
  ServerStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace seil::serve
