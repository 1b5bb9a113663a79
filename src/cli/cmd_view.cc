// geomocap view: plays a clip (GLB, glTF, BVH) in the web viewer of examples/viewer, which a
// tiny HTTP/1.1 server on 127.0.0.1 serves with the clip until Ctrl-C. The server answers GET
// only, with the viewer's own files (those directly in its folder) and the clip (a .gltf's
// siblings too: its .bin and textures), each read afresh, so that a clip written again shows
// on a reload. One thread, non-blocking sockets and poll: a browser's idle preconnections do not
// hold up the others, and the timeout lets the loop notice Ctrl-C.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "commands.h"
#include "interrupt.h"

extern char** environ;

namespace geomocap::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kPollTimeoutMs = 200;             // how soon Ctrl-C is noticed
constexpr std::size_t kMaxRequestHead = 16384;  // bytes; a longer head is refused (431)
constexpr std::size_t kMaxConnections = 64;
constexpr auto kIdleTimeout = std::chrono::seconds(30);
constexpr auto kDrainTimeout = std::chrono::seconds(1);

struct ViewArgs {
  std::string file;
  int port = 0;
  bool no_browser = false;
  bool quiet = false;
};

int Fail(const std::string& message) {
  std::fprintf(stderr, "geomocap view: error: %s\n", message.c_str());
  return kExitFailure;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The viewer's folder: $GEOMOCAP_VIEWER_DIR, else the source tree's (compiled in).
fs::path ViewerDir() {
  if (const char* dir = std::getenv("GEOMOCAP_VIEWER_DIR"); dir != nullptr && *dir != '\0') return dir;
  return fs::path(GEOMOCAP_SOURCE_DIR) / "examples" / "viewer";
}

// What the server may send.
struct Site {
  fs::path viewer_dir;
  fs::path clip_dir;
  std::string clip_name;  // the clip's file name in clip_dir
  bool siblings = false;  // a .gltf: the other files of clip_dir too
  std::string host_ip, host_name;  // the Host headers accepted: "127.0.0.1:PORT", "localhost:PORT"
};

const char* ContentType(const fs::path& file) {
  const std::string ext = Lower(file.extension().string());
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".glb") return "model/gltf-binary";
  if (ext == ".gltf") return "model/gltf+json";
  if (ext == ".bvh" || ext == ".txt" || ext == ".md") return "text/plain; charset=utf-8";
  if (ext == ".png") return "image/png";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  if (ext == ".webp") return "image/webp";
  if (ext == ".ktx2") return "image/ktx2";
  return "application/octet-stream";
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// One percent-encoded path segment as a file name; empty when malformed or when it could name
// anything but a visible file directly in the folder ("/", "\", NUL, ".", "..", ".hidden").
std::string FileNameFromSegment(std::string_view segment) {
  std::string name;
  for (std::size_t i = 0; i < segment.size(); ++i) {
    char c = segment[i];
    if (c == '%') {
      if (i + 2 >= segment.size()) return {};
      const int hi = HexDigit(segment[i + 1]), lo = HexDigit(segment[i + 2]);
      if (hi < 0 || lo < 0) return {};
      c = static_cast<char>(hi * 16 + lo);
      i += 2;
    }
    if (c == '/' || c == '\\' || c == '\0') return {};
    name += c;
  }
  if (name.empty() || name[0] == '.') return {};
  return name;
}

// For the query string of the URL printed: the clip's path in /clip/, percent-encoded once as a
// path segment and once more as a query value, so that any file name survives both decodings.
std::string PercentEncode(std::string_view s, std::string_view keep) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u) || c == '-' || c == '.' || c == '_' || c == '~' || keep.find(c) != std::string_view::npos) {
      out += c;
    } else {
      out += '%';
      out += kHex[u >> 4];
      out += kHex[u & 15];
    }
  }
  return out;
}

struct Response {
  int status = 200;
  std::string type = "text/plain; charset=utf-8";
  std::string body;
};

Response Error(int status) {
  const char* text = status == 400 ? "bad request" : status == 403 ? "forbidden" : status == 405 ? "only GET" : status == 431 ? "request head too long" : "not found";
  return {status, "text/plain; charset=utf-8", std::string(text) + "\n"};
}

const char* Reason(int status) {
  switch (status) {
    case 200: return "OK";
    case 400: return "Bad Request";
    case 403: return "Forbidden";
    case 405: return "Method Not Allowed";
    case 431: return "Request Header Fields Too Large";
    default: return "Not Found";
  }
}

Response ServeFile(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return Error(404);
  const std::uintmax_t size = fs::file_size(file, ec);
  std::ifstream in(file, std::ios::binary);
  if (ec || !in) return Error(404);
  Response r;
  r.type = ContentType(file);
  r.body.resize(static_cast<std::size_t>(size));
  if (!in.read(r.body.data(), static_cast<std::streamsize>(size))) return Error(404);
  return r;
}

// The value of header `name` (lower case) in a request head, or empty.
std::string_view Header(std::string_view head, std::string_view name) {
  std::size_t pos = head.find("\r\n");
  while (pos != std::string_view::npos && pos + 2 < head.size()) {
    const std::size_t start = pos + 2;
    const std::size_t end = head.find("\r\n", start);
    const std::string_view line = head.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start);
    const std::size_t colon = line.find(':');
    if (colon != std::string_view::npos && Lower(std::string(line.substr(0, colon))) == name) {
      std::string_view value = line.substr(colon + 1);
      while (!value.empty() && (value.front() == ' ' || value.front() == '\t')) value.remove_prefix(1);
      while (!value.empty() && (value.back() == ' ' || value.back() == '\t')) value.remove_suffix(1);
      return value;
    }
    pos = end;
  }
  return {};
}

// `head` is everything before the blank line. Routes: "/" is index.html, "/NAME" a file of the
// viewer's folder, "/clip/NAME" the clip (or a sibling of a .gltf).
Response Route(const Site& site, std::string_view head, std::string* request_line) {
  const std::string_view line = head.substr(0, head.find("\r\n"));
  *request_line = std::string(line);
  const std::size_t sp1 = line.find(' ');
  const std::size_t sp2 = sp1 == std::string_view::npos ? sp1 : line.find(' ', sp1 + 1);
  if (sp2 == std::string_view::npos || !line.substr(sp2 + 1).starts_with("HTTP/1.")) return Error(400);
  if (line.substr(0, sp1) != "GET") return Error(405);
  // Another site's page that rebinds its name to 127.0.0.1 must not read the clip.
  const std::string host = Lower(std::string(Header(head, "host")));
  if (host != site.host_ip && host != site.host_name) return Error(403);
  std::string_view target = line.substr(sp1 + 1, sp2 - sp1 - 1);
  target = target.substr(0, target.find_first_of("?#"));
  if (target.empty() || target[0] != '/') return Error(400);
  if (target == "/") return ServeFile(site.viewer_dir / "index.html");
  constexpr std::string_view kClip = "/clip/";
  if (target.starts_with(kClip)) {
    const std::string name = FileNameFromSegment(target.substr(kClip.size()));
    if (name.empty() || (!site.siblings && name != site.clip_name)) return Error(404);
    return ServeFile(site.clip_dir / name);
  }
  const std::string name = FileNameFromSegment(target.substr(1));
  if (name.empty()) return Error(404);
  return ServeFile(site.viewer_dir / name);
}

std::string Serialize(const Response& r) {
  std::string out = "HTTP/1.1 " + std::to_string(r.status) + " " + Reason(r.status) + "\r\n";
  out += "Content-Type: " + r.type + "\r\n";
  out += "Content-Length: " + std::to_string(r.body.size()) + "\r\n";
  if (r.status == 405) out += "Allow: GET\r\n";
  // no-cache: a reload fetches the clip again. (no-store would do too, but Chromium then reports
  // a fetch whose body is read through a stream, as three.js's FileLoader reads the .bin of a
  // .gltf, as aborted: net::ERR_ABORTED, though the bytes arrive.)
  out += "Cache-Control: no-cache\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n";
  out += r.body;
  return out;
}

// One connection: a request head is read, one response written, then the socket is shut for
// writing and drained until the peer closes (closing with unread bytes would reset it and could
// lose the response's tail).
struct Connection {
  enum class State { kReading, kWriting, kDraining };
  int fd = -1;
  State state = State::kReading;
  std::string in, out;
  std::size_t sent = 0;
  Clock::time_point deadline;
};

class Server {
 public:
  Server(Site site, bool quiet) : site_(std::move(site)), quiet_(quiet) {}
  ~Server() {
    for (Connection& c : connections_) ::close(c.fd);
    if (listen_fd_ >= 0) ::close(listen_fd_);
  }

  // Binds 127.0.0.1:port (0: any free port); the port bound, or -1 with `error` set.
  int Listen(int port, std::string* error) {
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (listen_fd_ < 0) return SetError(error, "socket");
    const int one = 1;
    ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      return SetError(error, "cannot listen on 127.0.0.1:" + std::to_string(port));
    }
    if (::listen(listen_fd_, 32) != 0) return SetError(error, "listen");
    socklen_t len = sizeof addr;
    if (::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len) != 0) return SetError(error, "getsockname");
    const int bound = ntohs(addr.sin_port);
    site_.host_ip = "127.0.0.1:" + std::to_string(bound);
    site_.host_name = "localhost:" + std::to_string(bound);
    return bound;
  }

  // Serves until Ctrl-C or SIGTERM; false (and `error`) when poll fails otherwise.
  bool Run(std::string* error) {
    std::vector<pollfd> fds;
    while (!Interrupted()) {
      fds.clear();
      fds.push_back({listen_fd_, static_cast<short>(connections_.size() < kMaxConnections ? POLLIN : 0), 0});
      for (const Connection& c : connections_) {
        fds.push_back({c.fd, static_cast<short>(c.state == Connection::State::kWriting ? POLLOUT : POLLIN), 0});
      }
      const int ready = ::poll(fds.data(), fds.size(), kPollTimeoutMs);
      if (ready < 0) {
        if (errno == EINTR) continue;
        *error = std::string("poll: ") + std::strerror(errno);
        return false;
      }
      const Clock::time_point now = Clock::now();
      // fds[i + 1] is connections_[i]: the vector is only changed after this loop.
      for (std::size_t i = 0; i < connections_.size(); ++i) {
        Connection& c = connections_[i];
        if (fds[i + 1].revents != 0) Step(c, now);
        if (c.fd >= 0 && now > c.deadline) Close(c);
      }
      std::erase_if(connections_, [](const Connection& c) { return c.fd < 0; });
      if ((fds[0].revents & POLLIN) != 0) Accept(now);
    }
    return true;
  }

 private:
  int SetError(std::string* error, const std::string& what) {
    *error = what + ": " + std::strerror(errno);
    return -1;
  }

  void Accept(Clock::time_point now) {
    while (connections_.size() < kMaxConnections) {
      const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) return;  // EAGAIN: none left; anything else: the client gave up
      connections_.push_back({fd, Connection::State::kReading, {}, {}, 0, now + kIdleTimeout});
    }
  }

  void Close(Connection& c) {
    ::close(c.fd);
    c.fd = -1;
  }

  void Step(Connection& c, Clock::time_point now) {
    char buffer[4096];
    if (c.state == Connection::State::kReading) {
      const ssize_t n = ::recv(c.fd, buffer, sizeof buffer, 0);
      if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) return Close(c);
      if (n < 0) return;
      c.in.append(buffer, static_cast<std::size_t>(n));
      const std::size_t end = c.in.find("\r\n\r\n");
      Response response;
      std::string request_line;
      if (end != std::string::npos) {
        response = Route(site_, std::string_view(c.in).substr(0, end), &request_line);
      } else if (c.in.size() > kMaxRequestHead) {
        response = Error(431);
        request_line = "(request head over " + std::to_string(kMaxRequestHead) + " bytes)";
      } else {
        return;
      }
      if (!quiet_) std::fprintf(stderr, "geomocap view: %s -> %d\n", request_line.c_str(), response.status);
      c.out = Serialize(response);
      c.state = Connection::State::kWriting;
      c.deadline = now + kIdleTimeout;
    }
    if (c.state == Connection::State::kWriting) {
      while (c.sent < c.out.size()) {
        const ssize_t n = ::send(c.fd, c.out.data() + c.sent, c.out.size() - c.sent, MSG_NOSIGNAL);
        if (n < 0) {
          if (errno == EAGAIN || errno == EINTR) return;
          return Close(c);
        }
        c.sent += static_cast<std::size_t>(n);
        c.deadline = now + kIdleTimeout;
      }
      ::shutdown(c.fd, SHUT_WR);
      c.state = Connection::State::kDraining;
      c.deadline = now + kDrainTimeout;
      return;
    }
    // Draining: discard whatever comes until the peer closes.
    const ssize_t n = ::recv(c.fd, buffer, sizeof buffer, 0);
    if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) Close(c);
  }

  Site site_;
  bool quiet_;
  int listen_fd_ = -1;
  std::vector<Connection> connections_;
};

// xdg-open, when there is a display to open a browser on; its output would only clutter ours.
// The child's pid, or -1.
pid_t OpenBrowser(const std::string& url, bool quiet) {
  const char* display = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((display == nullptr || *display == '\0') && (wayland == nullptr || *wayland == '\0')) {
    if (!quiet) std::fprintf(stderr, "geomocap view: no display (DISPLAY, WAYLAND_DISPLAY): open the URL in a browser\n");
    return -1;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  std::string program = "xdg-open";
  std::string arg = url;
  char* argv[] = {program.data(), arg.data(), nullptr};
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, "xdg-open", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    if (!quiet) std::fprintf(stderr, "geomocap view: cannot run xdg-open (%s): open the URL in a browser\n", std::strerror(rc));
    return -1;
  }
  return pid;
}

int RunView(const ViewArgs& args) {
  const fs::path clip(args.file);
  std::error_code ec;
  if (!fs::exists(clip, ec)) return Fail(args.file + ": no such file");
  if (!fs::is_regular_file(clip, ec)) return Fail(args.file + ": not a regular file");
  const std::string ext = Lower(clip.extension().string());
  if (ext != ".glb" && ext != ".gltf" && ext != ".bvh") {
    return Fail(args.file + ": not a clip the viewer plays (the name must end in .glb, .gltf or .bvh)");
  }
  if (!std::ifstream(clip, std::ios::binary)) return Fail(args.file + ": cannot be read");
  const fs::path viewer_dir = ViewerDir();
  for (const char* name : {"index.html", "viewer.bundle.js"}) {
    if (!fs::is_regular_file(viewer_dir / name, ec)) {
      return Fail("the viewer's " + (viewer_dir / name).string() + " is missing (GEOMOCAP_VIEWER_DIR names the folder of index.html)");
    }
  }

  Site site;
  site.viewer_dir = viewer_dir;
  site.clip_dir = fs::absolute(clip, ec).parent_path();
  site.clip_name = clip.filename().string();
  site.siblings = ext == ".gltf";
  Server server(site, args.quiet);
  std::string error;
  const int port = server.Listen(args.port, &error);
  if (port < 0) return Fail(error);

  const std::string url = "http://127.0.0.1:" + std::to_string(port) + "/?file=" +
                          PercentEncode("/clip/" + PercentEncode(site.clip_name, ""), "/");
  std::printf("%s\n", url.c_str());
  std::fflush(stdout);
  if (!args.quiet) {
    std::fprintf(stderr, "geomocap view: serving %s with the viewer in %s on 127.0.0.1:%d; Ctrl-C stops\n", args.file.c_str(),
                 viewer_dir.c_str(), port);
  }
  const pid_t browser = args.no_browser ? -1 : OpenBrowser(url, args.quiet);
  const bool ok = server.Run(&error);
  if (browser > 0) ::waitpid(browser, nullptr, WNOHANG);
  if (!ok) return Fail(error);
  if (!args.quiet) std::fprintf(stderr, "geomocap view: stopped\n");
  return kExitOk;
}

}  // namespace

void AddViewCommand(CLI::App& app, Runner* runner) {
  auto args = std::make_shared<ViewArgs>();
  CLI::App* cmd = app.add_subcommand(
      "view", "Play a clip (.glb, .gltf, .bvh) in the web viewer (examples/viewer), served on 127.0.0.1 until Ctrl-C");
  cmd->add_option("file", args->file, "The clip: a .glb, a .gltf (its .bin and textures are served from its folder) or a .bvh")
      ->required();
  cmd->add_option("--port", args->port, "The port on 127.0.0.1 (0: any free one); the URL is printed on stdout")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  cmd->add_flag("--no-browser", args->no_browser, "Only print the URL; without it xdg-open opens it when there is a display");
  cmd->add_flag("-q,--quiet", args->quiet, "Nothing on stderr but errors (no request log)");
  cmd->footer("The viewer's files come from $GEOMOCAP_VIEWER_DIR when set, else from the source tree's examples/viewer.");
  cmd->callback([runner, args] { *runner = [args] { return RunView(*args); }; });
}

}  // namespace geomocap::cli
