#include "seil/serve/policy_server.h"

#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <thread>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include "seil/serve/policy_service.h"

namespace seil::serve {
namespace {

using Ws = websocketpp::server<websocketpp::config::asio>;
using Clock = std::chrono::steady_clock;

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

struct Connection {
  int pending = 0;  // requests queued or running
  bool closed = false;
};

struct Job {
  websocketpp::connection_hdl hdl;
  std::shared_ptr<Connection> connection;
  std::string payload;
  Clock::time_point received;
};

}  // namespace

struct PolicyServer::Impl {
  const PolicyService& service;
  ServerOptions options;
  Ws ws;
  std::string metadata;
  std::thread network, worker;
  bool started = false, stopped = false;

  mutable std::mutex mutex;  // guards everything below
  std::condition_variable wake;
  std::deque<Job> queue;
  std::map<websocketpp::connection_hdl, std::shared_ptr<Connection>, std::owner_less<websocketpp::connection_hdl>>
      connections;
  bool stopping = false;
  ServerStats stats;

  Impl(const PolicyService& s, ServerOptions o) : service(s), options(std::move(o)) {
    metadata = encode_metadata(service.metadata());
    ws.clear_access_channels(websocketpp::log::alevel::all);
    ws.clear_error_channels(websocketpp::log::elevel::all);
    ws.init_asio();
    ws.set_reuse_addr(true);
    ws.set_max_message_size(options.max_message_bytes);
    ws.set_close_handshake_timeout(1000);
    ws.set_open_handshake_timeout(5000);
    ws.set_socket_init_handler([this](websocketpp::connection_hdl, asio::ip::tcp::socket& socket) {
      std::error_code ec;
      socket.set_option(asio::socket_base::send_buffer_size(options.socket_send_buffer), ec);
      socket.set_option(asio::ip::tcp::no_delay(true), ec);
    });
    ws.set_validate_handler([this](websocketpp::connection_hdl h) { return admit(h); });
    ws.set_http_handler([this](websocketpp::connection_hdl h) { http(h); });
    ws.set_open_handler([this](websocketpp::connection_hdl h) { open(h); });
    ws.set_close_handler([this](websocketpp::connection_hdl h) { close(h); });
    ws.set_message_handler([this](websocketpp::connection_hdl h, Ws::message_ptr m) { message(h, m); });
    std::error_code ec;
    asio::ip::address address = asio::ip::make_address(options.host, ec);
    if (ec) throw Error("serve: --host '" + options.host + "': not an IP address (" + ec.message() + ")");
    ws.listen(asio::ip::tcp::endpoint(address, static_cast<unsigned short>(options.port)), ec);
    if (ec)
      throw Error("serve: cannot listen on " + options.host + ":" + std::to_string(options.port) + ": " + ec.message());
    ws.start_accept(ec);
    if (ec) throw Error("serve: cannot accept connections: " + ec.message());
  }

  bool admit(websocketpp::connection_hdl h) {
    std::lock_guard<std::mutex> lock(mutex);
    if (static_cast<int>(connections.size()) < options.max_connections) return true;
    ws.get_con_from_hdl(h)->set_status(websocketpp::http::status_code::service_unavailable);
    ++stats.refused;
    return false;
  }

  void http(websocketpp::connection_hdl h) {
    Ws::connection_ptr con = ws.get_con_from_hdl(h);
    if (con->get_resource() == "/healthz") {
      con->set_status(websocketpp::http::status_code::ok);
      con->append_header("Content-Type", "text/plain");
      con->set_body("ok\n");
    } else {
      con->set_status(websocketpp::http::status_code::not_found);
      con->set_body("not found: a websocket policy server; GET /healthz\n");
    }
  }

  void open(websocketpp::connection_hdl h) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      connections[h] = std::make_shared<Connection>();
      stats.connections = static_cast<int>(connections.size());
    }
    std::error_code ec;
    ws.send(h, metadata, websocketpp::frame::opcode::binary, ec);
  }

  void close(websocketpp::connection_hdl h) {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = connections.find(h);
    if (it == connections.end()) return;
    it->second->closed = true;
    connections.erase(it);
    stats.connections = static_cast<int>(connections.size());
  }

  // On the network thread.
  void drop(websocketpp::connection_hdl h, const std::string& why, std::uint64_t ServerStats::*count) {
    spdlog::warn("serve: closing a connection: {}", why);
    {
      std::lock_guard<std::mutex> lock(mutex);
      ++(stats.*count);
    }
    std::error_code ec;
    ws.close(h, websocketpp::close::status::policy_violation, why, ec);
  }

  void send_error(websocketpp::connection_hdl h, const std::string& what) {
    std::error_code ec;
    ws.send(h, what, websocketpp::frame::opcode::text, ec);
  }

  void message(websocketpp::connection_hdl h, Ws::message_ptr m) {
    const Clock::time_point received = Clock::now();
    if (m->get_opcode() != websocketpp::frame::opcode::binary) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        ++stats.errors;
      }
      send_error(h, "request: expected a binary frame of msgpack, got a text frame");
      return;
    }
    std::unique_lock<std::mutex> lock(mutex);
    auto it = connections.find(h);
    if (it == connections.end()) return;
    const std::shared_ptr<Connection> c = it->second;
    if (c->pending >= options.max_pending) {
      lock.unlock();
      drop(h, "more than " + std::to_string(options.max_pending) + " requests unanswered",
           &ServerStats::dropped_pending);
      return;
    }
    ++c->pending;
    ++stats.requests;
    stats.queued_bytes += m->get_payload().size();
    queue.push_back(Job{h, c, std::move(m->get_raw_payload()), received});
    lock.unlock();
    wake.notify_one();
  }

  // On the network thread, once the model's answer is ready.
  void deliver(websocketpp::connection_hdl h, const std::shared_ptr<Connection>& c, const std::string& reply,
               bool error) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      --c->pending;
      if (c->closed) return;
    }
    std::error_code ec;
    Ws::connection_ptr con = ws.get_con_from_hdl(h, ec);
    if (ec || con->get_state() != websocketpp::session::state::open) return;
    if (con->get_buffered_amount() > options.max_unread_bytes) {
      drop(h, "the client does not read its replies (" + std::to_string(con->get_buffered_amount()) + " bytes unread)",
           &ServerStats::dropped_unread);
      return;
    }
    ws.send(h, reply, error ? websocketpp::frame::opcode::text : websocketpp::frame::opcode::binary, ec);
  }

  void work() {
    for (;;) {
      Job job;
      {
        std::unique_lock<std::mutex> lock(mutex);
        wake.wait(lock, [this] { return stopping || !queue.empty(); });
        if (stopping) return;
        job = std::move(queue.front());
        queue.pop_front();
        stats.queued_bytes -= job.payload.size();
        if (job.connection->closed) {
          --job.connection->pending;
          continue;
        }
      }
      const Clock::time_point start = Clock::now();
      std::string reply;
      bool error = false;
      try {
        Message m = decode_message(job.payload.data(), job.payload.size(), options.limits);
        const Clock::time_point decoded = Clock::now();
        if (m.is_control) {
          service.control(m.control);
          reply = encode_control_reply(m.control.kind);
        } else {
          Reply r = service.act(std::move(m.request));
          r.timing.queue_ms = ms_between(job.received, start);
          r.timing.decode_ms = ms_between(start, decoded);
          r.timing.total_ms = ms_between(job.received, Clock::now());
          reply = encode_reply(r);
        }
      } catch (const MessageError& e) {
        reply = e.what();
        error = true;
      } catch (const std::exception& e) {
        reply = std::string("server: ") + e.what();
        error = true;
      }
      if (error) {
        std::lock_guard<std::mutex> lock(mutex);
        ++stats.errors;
      }
      job.payload = std::string();
      asio::post(ws.get_io_service(), [this, h = job.hdl, c = job.connection, reply = std::move(reply), error] {
        deliver(h, c, reply, error);
      });
    }
  }
};

PolicyServer::PolicyServer(const PolicyService& service, ServerOptions options)
    : impl_(std::make_unique<Impl>(service, std::move(options))) {}

PolicyServer::~PolicyServer() { stop(); }

int PolicyServer::port() const {
  std::error_code ec;
  const auto endpoint = impl_->ws.get_local_endpoint(ec);
  return ec ? -1 : endpoint.port();
}

void PolicyServer::start() {
  if (impl_->started) return;
  impl_->started = true;
  impl_->worker = std::thread([this] { impl_->work(); });
  impl_->network = std::thread([this] { impl_->ws.run(); });
}

void PolicyServer::stop() {
  Impl& s = *impl_;
  if (!s.started || s.stopped) return;
  s.stopped = true;
  {
    std::lock_guard<std::mutex> lock(s.mutex);
    s.stopping = true;
  }
  s.wake.notify_all();
  s.worker.join();
  asio::post(s.ws.get_io_service(), [&s] {
    std::error_code ec;
    s.ws.stop_listening(ec);
    std::vector<websocketpp::connection_hdl> open;
    {
      std::lock_guard<std::mutex> lock(s.mutex);
      for (const auto& entry : s.connections) open.push_back(entry.first);
    }
    for (const auto& h : open) s.ws.close(h, websocketpp::close::status::going_away, "server stopping", ec);
  });
  // Clients that answer the close leave at once; the rest are cut after a second.
  for (int i = 0; i < 20 && stats().connections > 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  s.ws.stop();
  s.network.join();
}

ServerStats PolicyServer::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stats;
}

}  // namespace seil::serve
