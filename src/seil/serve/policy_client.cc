#include "seil/serve/policy_client.h"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

namespace seil::serve {
namespace {

using WsClient = websocketpp::client<websocketpp::config::asio_client>;

struct Incoming {
  bool text = false;
  std::string payload;
};

}  // namespace

struct PolicyClient::Impl {
  std::string url;
  std::chrono::duration<double> timeout;
  WsClient ws;
  websocketpp::connection_hdl hdl;
  std::thread network;

  std::mutex mutex;  // guards the rest
  std::condition_variable arrived;
  std::deque<Incoming> inbox;
  bool closed = false;
  std::string close_reason;

  Incoming next() {
    std::unique_lock<std::mutex> lock(mutex);
    if (!arrived.wait_for(lock, timeout, [this] { return closed || !inbox.empty(); }))
      throw Error("policy client: " + url + ": no answer within " + std::to_string(timeout.count()) + " s");
    if (inbox.empty()) throw Error("policy client: " + url + ": connection closed (" + close_reason + ")");
    Incoming m = std::move(inbox.front());
    inbox.pop_front();
    return m;
  }

  void finish(const std::string& reason) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      closed = true;
      close_reason = reason;
    }
    arrived.notify_all();
  }
};

PolicyClient::PolicyClient(const std::string& url, double timeout_s) : impl_(std::make_unique<Impl>()) {
  Impl& c = *impl_;
  c.url = url;
  c.timeout = std::chrono::duration<double>(timeout_s);
  c.ws.clear_access_channels(websocketpp::log::alevel::all);
  c.ws.clear_error_channels(websocketpp::log::elevel::all);
  c.ws.init_asio();
  c.ws.set_socket_init_handler([](websocketpp::connection_hdl, asio::ip::tcp::socket& socket) {
    std::error_code ec;
    socket.set_option(asio::ip::tcp::no_delay(true), ec);
  });
  c.ws.set_message_handler([&c](websocketpp::connection_hdl, WsClient::message_ptr m) {
    {
      std::lock_guard<std::mutex> lock(c.mutex);
      c.inbox.push_back({m->get_opcode() == websocketpp::frame::opcode::text, std::move(m->get_raw_payload())});
    }
    c.arrived.notify_all();
  });
  c.ws.set_fail_handler(
      [&c](websocketpp::connection_hdl h) { c.finish(c.ws.get_con_from_hdl(h)->get_ec().message()); });
  c.ws.set_close_handler([&c](websocketpp::connection_hdl h) {
    const WsClient::connection_ptr con = c.ws.get_con_from_hdl(h);
    c.finish("code " + std::to_string(con->get_remote_close_code()) + ": " + con->get_remote_close_reason());
  });
  std::error_code ec;
  WsClient::connection_ptr con = c.ws.get_connection(url, ec);
  if (ec) throw Error("policy client: '" + url + "': " + ec.message());
  c.hdl = con->get_handle();
  c.ws.connect(con);
  c.network = std::thread([&c] { c.ws.run(); });
  try {
    const Incoming m = c.next();
    if (m.text) throw Error("policy client: " + url + ": the server refused: " + m.payload);
    metadata_ = decode_metadata(m.payload.data(), m.payload.size());
  } catch (...) {
    c.ws.stop();
    c.network.join();
    throw;
  }
}

PolicyClient::~PolicyClient() {
  Impl& c = *impl_;
  asio::post(c.ws.get_io_service(), [&c] {
    std::error_code ec;
    c.ws.close(c.hdl, websocketpp::close::status::normal, "", ec);
  });
  {
    std::unique_lock<std::mutex> lock(c.mutex);
    c.arrived.wait_for(lock, std::chrono::seconds(2), [&c] { return c.closed; });
  }
  c.ws.stop();
  c.network.join();
}

std::string PolicyClient::round_trip(const std::string& bytes) {
  Impl& c = *impl_;
  asio::post(c.ws.get_io_service(), [&c, bytes] {
    std::error_code ec;
    c.ws.send(c.hdl, bytes, websocketpp::frame::opcode::binary, ec);
    if (ec) c.finish("send failed: " + ec.message());
  });
  Incoming m = c.next();
  if (m.text) throw Error("policy server: " + m.payload);
  return std::move(m.payload);
}

Reply PolicyClient::infer_encoded(const std::string& request) {
  const std::string reply = round_trip(request);
  return decode_reply(reply.data(), reply.size());
}

Reply PolicyClient::infer(const Request& request) { return infer_encoded(encode_request(request)); }

void PolicyClient::episode_start(std::uint64_t seed) {
  (void)round_trip(encode_control({"episode_start", true, seed}));
}

}  // namespace seil::serve
