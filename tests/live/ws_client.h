// A blocking WebSocket client for the live tests (Boost.Beast), and a raw HTTP exchange.
#pragma once

#include <chrono>
#include <string>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

namespace geomocap::test {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;

class WsClient {
 public:
  // Connects to ws://127.0.0.1:port/stream (Origin `origin` unless empty); throws on failure.
  explicit WsClient(int port, const std::string& origin = "") : ws_(ioc_) {
    tcp::resolver resolver(ioc_);
    net::connect(ws_.next_layer(), resolver.resolve("127.0.0.1", std::to_string(port)));
    ws_.set_option(websocket::stream_base::decorator([origin](websocket::request_type& req) {
      if (!origin.empty()) req.set(beast::http::field::origin, origin);
    }));
    ws_.handshake("127.0.0.1:" + std::to_string(port), "/stream");
  }
  void Send(const std::string& text, bool binary = false) {
    ws_.binary(binary);
    ws_.write(net::buffer(text));
  }
  // The next message; throws beast::system_error when the stream ends (e.code()).
  std::string Read() {
    buffer_.consume(buffer_.size());
    ws_.read(buffer_);
    return beast::buffers_to_string(buffer_.data());
  }
  websocket::close_reason reason() const { return ws_.reason(); }
  websocket::stream<tcp::socket>& stream() { return ws_; }

 private:
  net::io_context ioc_;
  websocket::stream<tcp::socket> ws_;
  beast::flat_buffer buffer_;
};

// One HTTP/1.1 GET with the given Host; returns the status code and sets `body`.
inline int HttpGet(int port, const std::string& target, const std::string& host, std::string* body = nullptr) {
  net::io_context ioc;
  tcp::socket socket(ioc);
  tcp::resolver resolver(ioc);
  net::connect(socket, resolver.resolve("127.0.0.1", std::to_string(port)));
  beast::http::request<beast::http::empty_body> req(beast::http::verb::get, target, 11);
  req.set(beast::http::field::host, host);
  beast::http::write(socket, req);
  beast::flat_buffer buffer;
  beast::http::response<beast::http::string_body> res;
  beast::http::read(socket, buffer, res);
  if (body != nullptr) *body = res.body();
  return static_cast<int>(res.result_int());
}

}  // namespace geomocap::test
