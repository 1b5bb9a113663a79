#include "ws_server.h"

// GCC 12 at -O2 reports -Wnull-dereference inside Asio's scheduler and libstdc++'s streambuf
// once they are inlined here (the code is theirs, the warning a false positive of the inliner).
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include <atomic>
#include <cctype>
#include <chrono>
#include <deque>
#include <fstream>
#include <mutex>
#include <set>
#include <thread>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

namespace geomocap::live {
namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace fs = std::filesystem;
using tcp = net::ip::tcp;
using Message = std::shared_ptr<const std::string>;

constexpr auto kRequestDeadline = std::chrono::seconds(5);  // a request head, then its response

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

const char* ContentType(const fs::path& file) {
  const std::string ext = Lower(file.extension().string());
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".glb" || ext == ".vrm") return "model/gltf-binary";
  if (ext == ".png") return "image/png";
  return "application/octet-stream";
}

// A name that can only be a visible file directly in a folder.
bool IsPlainName(std::string_view name) {
  return !name.empty() && name[0] != '.' && name.find_first_of(std::string_view("/\\\0%", 4)) == std::string_view::npos;
}

bool ReadFile(const fs::path& file, std::string* body) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return false;
  std::ifstream in(file, std::ios::binary);
  if (!in) return false;
  body->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return !in.bad();
}

std::string Name(const tcp::socket& socket) {
  beast::error_code ec;
  const tcp::endpoint e = socket.remote_endpoint(ec);
  return ec ? std::string("client") : e.address().to_string() + ":" + std::to_string(e.port());
}

}  // namespace

class StreamSession;

struct WsServer::Impl {
  WsServerOptions options;
  net::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  std::thread thread;
  std::atomic<bool> finished{false};
  int port = 0;
  std::string host_ip, host_name, origin_ip, origin_name;
  std::set<std::shared_ptr<StreamSession>> sessions;  // network thread only
  std::mutex mutex;                                    // guards skeleton and glb
  Message skeleton, glb;
  std::atomic<long> clients{0}, clients_total{0}, clients_ready{0}, clients_dropped{0}, sent{0}, dropped{0};

  void Log(const std::string& s) const {
    if (options.log) options.log(s);
  }
  void Accept();
};

class StreamSession : public std::enable_shared_from_this<StreamSession> {
 public:
  StreamSession(tcp::socket socket, WsServer::Impl* server) : ws_(std::move(socket)), server_(server), name_(Name(beast::get_lowest_layer(ws_).socket())) {}

  void Start(http::request<http::string_body> request) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(server_->options.max_client_message);
    beast::get_lowest_layer(ws_).expires_never();
    ws_.async_accept(request, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return self->server_->Log("live: " + self->name_ + ": WebSocket handshake failed: " + ec.message());
      self->Opened();
    });
  }

  void Send(const Message& m) {
    if (closing_) return;
    if (static_cast<int>(queue_.size()) >= server_->options.queue_messages) {
      ++server_->dropped;
      ++dropped_;
      if (writing_) {
        if (queue_.size() < 2) return;  // only the message being written: the new one is the stale one
        queue_.erase(queue_.begin() + 1);
      } else {
        queue_.pop_front();
      }
    }
    queue_.push_back(m);
    if (!writing_) Write();
  }

  void Close() {
    closing_ = true;
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).close();
  }

 private:
  void Opened() {
    server_->sessions.insert(shared_from_this());
    ++server_->clients;
    ++server_->clients_total;
    server_->Log("live: " + name_ + " connected to the stream");
    Message skeleton;
    {
      std::lock_guard<std::mutex> lock(server_->mutex);
      skeleton = server_->skeleton;
    }
    if (skeleton) Send(skeleton);
    Read();
  }

  void Write() {
    writing_ = true;
    ws_.text(true);
    ws_.async_write(net::buffer(*queue_.front()), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->writing_ = false;
      if (ec) return self->Remove(ec == net::error::operation_aborted ? "" : "write: " + ec.message());
      ++self->server_->sent;
      self->queue_.pop_front();
      if (!self->queue_.empty() && !self->closing_) self->Write();
    });
  }

  void Read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec == websocket::error::closed) return self->Remove("closed the stream");
      if (ec == websocket::error::message_too_big) {
        return self->Drop("a message over " + std::to_string(self->server_->options.max_client_message) + " bytes");
      }
      if (ec == net::error::operation_aborted || self->closing_) return self->Remove("");
      if (ec) return self->Remove("left (" + ec.message() + ")");
      self->Received();
    });
  }

  // The only message a client may send: {"version": 1, "type": "hello", ...} (docs/LIVE.md).
  void Received() {
    if (!ws_.got_text()) return Drop("a binary message");
    const std::string text = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded()) return Drop("a message that is not JSON");
    if (!j.is_object()) return Drop("a JSON message that is not an object");
    if (!j.contains("version") || !j["version"].is_number_integer() || j["version"].get<long>() != 1) {
      return Drop("a message without \"version\": 1");
    }
    if (!j.contains("type") || !j["type"].is_string() || j["type"].get<std::string>() != "hello") {
      return Drop("a message whose \"type\" is not \"hello\"");
    }
    std::string client = j.contains("client") && j["client"].is_string() ? j["client"].get<std::string>() : "?";
    if (client.size() > 80) client.resize(80);
    for (char& c : client) {
      if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
    }
    server_->Log("live: " + name_ + " says hello (" + client + ")");
    if (!ready_) {
      ready_ = true;
      ++server_->clients_ready;
    }
    Read();
  }

  void Drop(const std::string& reason) {
    server_->Log("live: " + name_ + " dropped: it sent " + reason);
    ++server_->clients_dropped;
    closing_ = true;
    queue_.clear();
    ws_.async_close(websocket::close_reason(websocket::close_code::policy_error, "bad message"),
                    [self = shared_from_this()](beast::error_code) { self->Remove(""); });
  }

  void Remove(const std::string& why) {
    closing_ = true;
    if (server_->sessions.erase(shared_from_this()) == 0) return;
    --server_->clients;
    if (ready_) --server_->clients_ready;
    if (!why.empty()) server_->Log("live: " + name_ + " " + why + " (" + std::to_string(dropped_) + " stale frames dropped for it)");
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().close(ec);
  }

  websocket::stream<beast::tcp_stream> ws_;
  WsServer::Impl* server_;
  std::string name_;
  beast::flat_buffer buffer_;
  std::deque<Message> queue_;
  bool writing_ = false, closing_ = false, ready_ = false;
  long dropped_ = 0;
};

namespace {

// One HTTP request: a file, or the upgrade to the stream.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, WsServer::Impl* server) : stream_(std::move(socket)), server_(server) {}

  void Start() {
    parser_.header_limit(8192);
    parser_.body_limit(1024);
    stream_.expires_after(kRequestDeadline);
    http::async_read(stream_, buffer_, parser_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        if (ec != http::error::end_of_stream && ec != net::error::operation_aborted) {
          self->server_->Log("live: " + Name(self->stream_.socket()) + ": bad HTTP request (" + ec.message() + ")");
        }
        return;
      }
      self->Handle(self->parser_.release());
    });
  }

 private:
  void Handle(http::request<http::string_body> req) {
    const std::string host = Lower(std::string(req[http::field::host]));
    if (host != server_->host_ip && host != server_->host_name) return Reply(req, http::status::forbidden, "forbidden");
    const std::string target(req.target());
    const std::string path = target.substr(0, target.find('?'));
    if (websocket::is_upgrade(req)) {
      if (path != "/stream") return Reply(req, http::status::not_found, "not found");
      const std::string origin = Lower(std::string(req[http::field::origin]));
      // A browser always sends Origin; other clients may not. A page of another site may not.
      if (!origin.empty() && origin != server_->origin_ip && origin != server_->origin_name && origin != "null") {
        server_->Log("live: refused a stream connection from the page of " + origin);
        return Reply(req, http::status::forbidden, "forbidden");
      }
      if (server_->clients.load() >= server_->options.max_clients) return Reply(req, http::status::service_unavailable, "too many clients");
      std::make_shared<StreamSession>(stream_.release_socket(), server_)->Start(std::move(req));
      return;
    }
    if (req.method() != http::verb::get) return Reply(req, http::status::method_not_allowed, "only GET");
    std::string body;
    if (path == "/avatar.glb") {
      Message glb;
      {
        std::lock_guard<std::mutex> lock(server_->mutex);
        glb = server_->glb;
      }
      if (!glb) return Reply(req, http::status::service_unavailable, "the avatar is made at the first frame");
      return Send(req, *glb, "model/gltf-binary");
    }
    constexpr std::string_view kAvatar = "/avatar/";
    if (std::string_view(path).starts_with(kAvatar)) {
      const fs::path& avatar = server_->options.avatar;
      if (avatar.empty() || path.substr(kAvatar.size()) != avatar.filename().string() || !ReadFile(avatar, &body)) {
        return Reply(req, http::status::not_found, "not found");
      }
      return Send(req, std::move(body), ContentType(avatar));
    }
    const std::string name = path == "/" ? "live.html" : path.substr(1);
    if (!IsPlainName(name) || !ReadFile(server_->options.viewer_dir / name, &body)) return Reply(req, http::status::not_found, "not found");
    Send(req, std::move(body), ContentType(name));
  }

  void Reply(const http::request<http::string_body>& req, http::status status, const char* text) {
    Send(req, std::string(text) + "\n", "text/plain; charset=utf-8", status);
  }

  void Send(const http::request<http::string_body>& req, std::string body, const char* type, http::status status = http::status::ok) {
    auto res = std::make_shared<http::response<http::string_body>>(status, req.version());
    res->set(http::field::content_type, type);
    res->set(http::field::cache_control, "no-cache");
    res->set("X-Content-Type-Options", "nosniff");
    res->keep_alive(false);
    res->body() = std::move(body);
    res->prepare_payload();
    stream_.expires_after(kRequestDeadline);
    http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code, std::size_t) {
      beast::error_code ec;
      self->stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    });
  }

  beast::tcp_stream stream_;
  WsServer::Impl* server_;
  beast::flat_buffer buffer_;
  http::request_parser<http::string_body> parser_;
};

}  // namespace

void WsServer::Impl::Accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted || !acceptor.is_open()) return;
    if (!ec) std::make_shared<HttpSession>(std::move(socket), this)->Start();
    Accept();
  });
}

WsServer::WsServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

StatusOr<std::unique_ptr<WsServer>> WsServer::Start(const WsServerOptions& options) {
  if (options.queue_messages < 1) return InvalidArgumentError("live server: queue_messages must be at least 1");
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  const std::string where = "127.0.0.1:" + std::to_string(options.port);
  beast::error_code ec;
  const tcp::endpoint endpoint(net::ip::make_address_v4("127.0.0.1"), static_cast<unsigned short>(options.port));
  impl->acceptor.open(endpoint.protocol(), ec);
  if (!ec) impl->acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) impl->acceptor.bind(endpoint, ec);
  if (!ec) impl->acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    return IoError("cannot listen on " + where + ": " + ec.message() +
                   (ec == net::error::address_in_use ? " (another program uses the port: give another with --port, or 0 for any free one)" : ""));
  }
  impl->port = impl->acceptor.local_endpoint().port();
  const std::string p = std::to_string(impl->port);
  impl->host_ip = "127.0.0.1:" + p;
  impl->host_name = "localhost:" + p;
  impl->origin_ip = "http://127.0.0.1:" + p;
  impl->origin_name = "http://localhost:" + p;
  impl->Accept();
  Impl* raw = impl.get();
  impl->thread = std::thread([raw] {
    raw->ioc.run();
    raw->finished = true;
  });
  return std::unique_ptr<WsServer>(new WsServer(std::move(impl)));
}

WsServer::~WsServer() {
  Impl* s = impl_.get();
  net::post(s->ioc, [s] {
    beast::error_code ec;
    s->acceptor.close(ec);
    const auto sessions = s->sessions;
    for (const auto& session : sessions) session->Close();
  });
  // Requests still being read end at their deadline; the stop does not wait for them.
  for (int k = 0; k < 50 && !s->finished; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  s->ioc.stop();
  s->thread.join();
  s->sessions.clear();
}

int WsServer::port() const { return impl_->port; }

void WsServer::SetSkeleton(std::string message, std::string avatar_glb) {
  auto m = std::make_shared<const std::string>(std::move(message));
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->skeleton = m;
    impl_->glb = std::make_shared<const std::string>(std::move(avatar_glb));
  }
  Impl* s = impl_.get();
  net::post(s->ioc, [s, m] {
    for (const auto& session : s->sessions) session->Send(m);
  });
}

void WsServer::Publish(std::string message) {
  auto m = std::make_shared<const std::string>(std::move(message));
  Impl* s = impl_.get();
  net::post(s->ioc, [s, m] {
    for (const auto& session : s->sessions) session->Send(m);
  });
}

WsServerStats WsServer::stats() const {
  WsServerStats st;
  st.clients = impl_->clients.load();
  st.clients_total = impl_->clients_total.load();
  st.clients_ready = impl_->clients_ready.load();
  st.clients_dropped = impl_->clients_dropped.load();
  st.messages_sent = impl_->sent.load();
  st.messages_dropped = impl_->dropped.load();
  return st;
}

}  // namespace geomocap::live
