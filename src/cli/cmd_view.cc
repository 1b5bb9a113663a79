// geomocap view: plays a clip (GLB, glTF, BVH) in the web viewer of examples/viewer, served
// with the clip on 127.0.0.1 until Ctrl-C by cpp-httplib (Debian's libcpp-httplib). The server
// answers GET only, to Host 127.0.0.1:PORT or localhost:PORT (another site's page that rebinds
// its name to 127.0.0.1 gets 403), with the viewer's own files (those directly in its folder),
// the clip, and for a .gltf the files it names (buffers and images), each resolved inside the
// clip's folder with links followed: a name that leads out of the folder, or a file the .gltf
// does not name, is 404. Files are read afresh per request, so a clip written again shows on a
// reload.
//
// Slow and idle clients cannot starve the others: every connection has its own thread (up to
// kMaxConnections; past that the oldest connection still sending its request is dropped), one
// request per connection, and a request head must arrive within kHeadDeadline of the
// connection, a deadline that trickling bytes does not extend (httplib's own read timeout, reset
// by every byte, bounds only the silences).
#include <fcntl.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <netinet/in.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <httplib.h>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "common.h"
#include "interrupt.h"

extern char** environ;

namespace geomocap::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr auto kHeadDeadline = std::chrono::seconds(5);       // from the connection to the end of its request head
constexpr auto kResponseDeadline = std::chrono::seconds(60);  // then to the end of the response
constexpr int kReadTimeoutS = 2;                               // httplib: the longest silence while reading
constexpr int kWriteTimeoutS = 10;                             // ... and while writing
constexpr std::size_t kMaxConnections = 256;                   // threads at once
constexpr auto kPollInterval = std::chrono::milliseconds(50);  // how soon Ctrl-C and deadlines are noticed

struct ViewArgs {
  std::string file;
  int port = 0;
  bool no_browser = false;
  bool quiet = false;
};

int Fail(const std::string& message) { return cli::Fail("view", IoError(message)); }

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
  fs::path clip_dir;      // canonical
  std::string clip_name;  // the clip's file name in clip_dir
  bool gltf = false;      // a .gltf: the files it names too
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

// A decoded file name that can only name a visible file directly in a folder: no "/", "\\",
// NUL, no ".", "..", ".hidden".
bool IsPlainName(std::string_view name) {
  return !name.empty() && name[0] != '.' && name.find_first_of(std::string_view("/\\\0", 3)) == std::string_view::npos;
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// A glTF URI (RFC 3986, percent-encoded) as the relative file name a browser requests; empty
// for data: URIs, absolute URIs and malformed escapes.
std::string UriToName(std::string_view uri) {
  if (uri.empty() || uri.starts_with("data:") || uri.find(':') != std::string_view::npos || uri[0] == '/') return {};
  std::string name;
  for (std::size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] != '%') {
      name += uri[i];
      continue;
    }
    if (i + 2 >= uri.size() || HexDigit(uri[i + 1]) < 0 || HexDigit(uri[i + 2]) < 0) return {};
    name += static_cast<char>(HexDigit(uri[i + 1]) * 16 + HexDigit(uri[i + 2]));
    i += 2;
  }
  return name;
}

// Whether `file`, links resolved, lies inside the canonical folder `dir`.
bool Inside(const fs::path& dir, const fs::path& file) {
  std::error_code ec;
  const fs::path resolved = fs::canonical(file, ec);
  if (ec) return false;
  auto f = resolved.begin();
  for (auto d = dir.begin(); d != dir.end(); ++d, ++f) {
    if (f == resolved.end() || *f != *d) return false;
  }
  return f != resolved.end();
}

// The files a .gltf names (its buffers' and images' URIs), read afresh: a clip written again
// may name others.
std::vector<std::string> NamedFiles(const fs::path& gltf) {
  std::vector<std::string> names;
  std::ifstream in(gltf, std::ios::binary);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return names;
  for (const char* key : {"buffers", "images"}) {
    if (!j.contains(key) || !j[key].is_array()) continue;
    for (const nlohmann::json& item : j[key]) {
      if (!item.is_object() || !item.contains("uri") || !item["uri"].is_string()) continue;
      std::string name = UriToName(item["uri"].get<std::string>());
      if (!name.empty()) names.push_back(std::move(name));
    }
  }
  return names;
}

void Reply(httplib::Response& res, int status, const char* text) {
  res.status = status;
  res.set_content(std::string(text) + "\n", "text/plain; charset=utf-8");
}

void ServeFile(const fs::path& file, httplib::Response& res) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return Reply(res, 404, "not found");
  const std::uintmax_t size = fs::file_size(file, ec);
  std::ifstream in(file, std::ios::binary);
  if (ec || !in) return Reply(res, 404, "not found");
  std::string body(static_cast<std::size_t>(size), '\0');
  if (!in.read(body.data(), static_cast<std::streamsize>(size))) return Reply(res, 404, "not found");
  res.status = 200;
  res.set_content(std::move(body), ContentType(file));
}

// Routes, on the decoded path: "/" is index.html, "/NAME" a file of the viewer's folder,
// "/clip/NAME" the clip (or, for a .gltf, a file it names, inside its folder).
void Route(const Site& site, const httplib::Request& req, httplib::Response& res) {
  const std::string& path = req.path;
  if (path.empty() || path[0] != '/') return Reply(res, 400, "bad request");
  if (path == "/") return ServeFile(site.viewer_dir / "index.html", res);
  constexpr std::string_view kClip = "/clip/";
  if (std::string_view(path).starts_with(kClip)) {
    const std::string name = path.substr(kClip.size());
    if (name == site.clip_name && IsPlainName(name)) return ServeFile(site.clip_dir / name, res);
    if (!site.gltf || name.empty()) return Reply(res, 404, "not found");
    const std::vector<std::string> named = NamedFiles(site.clip_dir / site.clip_name);
    if (std::find(named.begin(), named.end(), name) == named.end()) return Reply(res, 404, "not found");
    if (!Inside(site.clip_dir, site.clip_dir / name)) return Reply(res, 404, "not found");  // a link out of the folder
    return ServeFile(site.clip_dir / name, res);
  }
  const std::string name = path.substr(1);
  if (!IsPlainName(name)) return Reply(res, 404, "not found");
  ServeFile(site.viewer_dir / name, res);
}

// httplib's task queue, one thread per connection, with the deadlines httplib lacks. It learns
// each connection's socket as httplib hands it over (enqueue runs on the accepting thread right
// after accept: the one socket on our port it does not know yet) and holds a duplicate of it,
// so that a watchdog can shut a connection down past its deadline without ever touching a
// descriptor number that was closed and reused.
class ConnectionThreads : public httplib::TaskQueue {
 public:
  explicit ConnectionThreads(int port) : port_(port), watchdog_([this] { Watch(); }) {}
  ~ConnectionThreads() override { shutdown(); }

  void enqueue(std::function<void()> fn) override {
    auto c = std::make_shared<Connection>();
    c->deadline = Clock::now() + kHeadDeadline;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      FindSocket(c.get());
      if (live_.size() >= kMaxConnections) {
        // Full: the oldest connection still without its request head makes room.
        for (const auto& old : live_) {
          if (!old->head_done) {
            Drop(old.get());
            break;
          }
        }
      }
      live_.push_back(c);
      ++running_;
    }
    std::thread([this, c, fn = std::move(fn)] {
      current_ = c.get();
      fn();
      current_ = nullptr;
      std::lock_guard<std::mutex> lock(mutex_);
      if (c->fd >= 0) ::close(c->fd);
      c->fd = -1;
      live_.remove(c);
      --running_;
      done_.notify_all();
    }).detach();
  }

  void shutdown() override {
    std::unique_lock<std::mutex> lock(mutex_);
    if (stopping_ && running_ == 0 && !watchdog_.joinable()) return;
    stopping_ = true;
    for (const auto& c : live_) Drop(c.get());
    done_.notify_all();
    done_.wait(lock, [this] { return running_ == 0; });
    lock.unlock();
    if (watchdog_.joinable()) watchdog_.join();
  }

  // Called on the connection's thread once its request head is in: the response deadline.
  static void HeadArrived() {
    if (current_ != nullptr) {
      current_->head_done = true;
      current_->deadline = Clock::now() + kResponseDeadline;
    }
  }

 private:
  struct Connection {
    int fd = -1;       // our duplicate of the socket, -1 when it could not be found
    ino_t inode = 0;
    std::atomic<bool> head_done{false};
    std::atomic<Clock::time_point> deadline{};
    bool dropped = false;
  };

  // The socket accepted last: connected to our port, not listening, not one we know.
  void FindSocket(Connection* c) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator("/proc/self/fd", ec)) {
      const int fd = std::atoi(entry.path().filename().c_str());
      struct stat st {};
      if (::fstat(fd, &st) != 0 || !S_ISSOCK(st.st_mode)) continue;
      if (std::any_of(live_.begin(), live_.end(), [&](const auto& k) { return k->inode == st.st_ino; })) continue;
      int listening = 0;
      socklen_t len = sizeof listening;
      if (::getsockopt(fd, SOL_SOCKET, SO_ACCEPTCONN, &listening, &len) != 0 || listening != 0) continue;
      sockaddr_in local{};
      len = sizeof local;
      if (::getsockname(fd, reinterpret_cast<sockaddr*>(&local), &len) != 0 || local.sin_family != AF_INET || ntohs(local.sin_port) != port_) continue;
      c->fd = ::fcntl(fd, F_DUPFD_CLOEXEC, 0);
      c->inode = st.st_ino;
      return;
    }
  }

  void Drop(Connection* c) {
    if (c->fd >= 0 && !c->dropped) ::shutdown(c->fd, SHUT_RDWR);
    c->dropped = true;
  }

  void Watch() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stopping_) {
      done_.wait_for(lock, kPollInterval);
      const Clock::time_point now = Clock::now();
      for (const auto& c : live_) {
        if (now > c->deadline.load()) Drop(c.get());
      }
    }
  }

  const int port_;
  std::mutex mutex_;
  std::condition_variable done_;
  std::list<std::shared_ptr<Connection>> live_;
  int running_ = 0;
  bool stopping_ = false;
  std::thread watchdog_;
  static thread_local Connection* current_;
};

thread_local ConnectionThreads::Connection* ConnectionThreads::current_ = nullptr;

// httplib's server with a deep accept queue: it listens with a backlog of 5, and a burst of
// connections (a client opening hundreds at once) would have the kernel drop the SYNs past it,
// so that a normal client's connect waits a second for its retransmission.
class Server : public httplib::Server {
 public:
  void DeepenBacklog() { ::listen(svr_sock_, SOMAXCONN); }
};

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
  site.clip_dir = fs::canonical(fs::absolute(clip, ec).parent_path(), ec);
  if (ec) return Fail(args.file + ": " + ec.message());
  site.clip_name = clip.filename().string();
  site.gltf = ext == ".gltf";

  Server server;
  const int port = args.port == 0 ? server.bind_to_any_port("127.0.0.1") : (server.bind_to_port("127.0.0.1", args.port) ? args.port : -1);
  if (port < 0) return Fail("cannot listen on 127.0.0.1:" + std::to_string(args.port) + ": " + std::strerror(errno));
  server.DeepenBacklog();
  site.host_ip = "127.0.0.1:" + std::to_string(port);
  site.host_name = "localhost:" + std::to_string(port);
  server.new_task_queue = [port] { return new ConnectionThreads(port); };
  server.set_keep_alive_max_count(1);  // one request per connection ("Connection: close")
  server.set_read_timeout(kReadTimeoutS, 0);
  server.set_write_timeout(kWriteTimeoutS, 0);
  server.set_payload_max_length(0);  // GET only: no request carries a body
  // no-cache: a reload fetches the clip again. (no-store would do too, but Chromium then reports
  // a fetch whose body is read through a stream, as three.js's FileLoader reads the .bin of a
  // .gltf, as aborted: net::ERR_ABORTED, though the bytes arrive.)
  server.set_default_headers({{"Cache-Control", "no-cache"}, {"X-Content-Type-Options", "nosniff"}});
  server.set_pre_routing_handler([&site](const httplib::Request& req, httplib::Response& res) {
    ConnectionThreads::HeadArrived();
    if (req.method != "GET") {
      res.set_header("Allow", "GET");
      Reply(res, 405, "only GET");
      return httplib::Server::HandlerResponse::Handled;
    }
    const std::string host = Lower(req.get_header_value("Host"));
    if (host != site.host_ip && host != site.host_name) {
      Reply(res, 403, "forbidden");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  server.Get(".*", [&site](const httplib::Request& req, httplib::Response& res) { Route(site, req, res); });
  server.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (res.body.empty()) Reply(res, res.status, res.status == 404 ? "not found" : "bad request");
  });
  if (!args.quiet) {
    server.set_logger([](const httplib::Request& req, const httplib::Response& res) {
      const std::string line = CutMessage(req.method + " " + req.target, 300);
      std::fprintf(stderr, "geomocap view: %s -> %d\n", line.c_str(), res.status);
    });
  }

  const std::string url = "http://127.0.0.1:" + std::to_string(port) + "/?file=" +
                          PercentEncode("/clip/" + PercentEncode(site.clip_name, ""), "/");
  std::printf("%s\n", url.c_str());
  std::fflush(stdout);
  if (!args.quiet) {
    std::fprintf(stderr, "geomocap view: serving %s with the viewer in %s on 127.0.0.1:%d; Ctrl-C stops\n", args.file.c_str(),
                 viewer_dir.c_str(), port);
  }
  const pid_t browser = args.no_browser ? -1 : OpenBrowser(url, args.quiet);
  std::atomic<bool> finished{false};
  std::thread listener([&] {
    server.listen_after_bind();
    finished = true;
  });
  while (!Interrupted() && !finished) std::this_thread::sleep_for(kPollInterval);
  // stop() does nothing until the listener runs: repeated until it has ended.
  while (!finished) {
    server.stop();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  listener.join();
  if (browser > 0) ::waitpid(browser, nullptr, WNOHANG);
  if (!Interrupted()) return Fail("the server on 127.0.0.1:" + std::to_string(port) + " stopped");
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
