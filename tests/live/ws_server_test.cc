// live::WsServer (the page and the pose stream) with real sockets: the protocol (the skeleton
// message first, then every message in order), several clients, a client that never reads
// (the publisher never waits; stale messages are dropped and counted, and the others still
// get the newest), a client that leaves, clients that send garbage (dropped, the reason
// logged), the Host and Origin checks, a port in use.
#include "ws_server.h"
#include "vmc_sender.h"

// GCC 12 at -O2: -Wnull-dereference inside Asio once inlined here (a false positive, as in
// src/live/ws_server.cc).
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include <sys/socket.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_paths.h"
#include "ws_client.h"

namespace geomocap::live {
namespace {

using namespace std::chrono_literals;
using test::WsClient;

struct Log {
  std::mutex mutex;
  std::vector<std::string> lines;
  bool Has(const std::string& part) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& l : lines) {
      if (l.find(part) != std::string::npos) return true;
    }
    return false;
  }
};

std::unique_ptr<WsServer> StartServer(Log* log, int queue = 2) {
  WsServerOptions o;
  o.viewer_dir = test::SourceDir() / "examples" / "viewer";
  o.queue_messages = queue;
  o.log = [log](const std::string& line) {
    std::lock_guard<std::mutex> lock(log->mutex);
    log->lines.push_back(line);
  };
  auto s = WsServer::Start(o);
  EXPECT_TRUE(s.ok()) << s.status().message();
  return std::move(*s);
}

std::string Pose(int k) { return R"({"version":1,"type":"pose","seq":)" + std::to_string(k) + "}"; }

template <typename F>
bool WaitFor(F done, std::chrono::milliseconds limit = 3000ms) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

TEST(WsServer, SkeletonFirstThenEveryMessageInOrderToSeveralClients) {
  Log log;
  auto server = StartServer(&log, 64);
  WsClient a(server->port()), b(server->port(), "http://127.0.0.1:" + std::to_string(server->port()));
  a.Send(R"({"version":1,"type":"hello","client":"test"})");
  ASSERT_TRUE(WaitFor([&] { return server->stats().clients == 2; }));
  server->SetSkeleton(R"({"version":1,"type":"skeleton"})", "glb");
  for (int k = 0; k < 20; ++k) server->Publish(Pose(k));
  for (WsClient* c : {&a, &b}) {
    EXPECT_EQ(nlohmann::json::parse(c->Read())["type"], "skeleton");
    for (int k = 0; k < 20; ++k) EXPECT_EQ(nlohmann::json::parse(c->Read())["seq"], k);
  }
  // A client that comes later gets the skeleton first, then the stream from where it is.
  WsClient late(server->port());
  ASSERT_TRUE(WaitFor([&] { return server->stats().clients == 3; }));
  server->Publish(Pose(20));
  EXPECT_EQ(nlohmann::json::parse(late.Read())["type"], "skeleton");
  EXPECT_EQ(nlohmann::json::parse(late.Read())["seq"], 20);
  EXPECT_EQ(server->stats().messages_dropped, 0);
  EXPECT_EQ(server->stats().clients_total, 3);
  EXPECT_TRUE(log.Has("says hello (test)"));
  std::string body;
  EXPECT_EQ(test::HttpGet(server->port(), "/avatar.glb", "127.0.0.1:" + std::to_string(server->port()), &body), 200);
  EXPECT_EQ(body, "glb");
}

TEST(WsServer, AClientThatNeverReadsStallsNothingAndLosesOnlyStaleFrames) {
  Log log;
  auto server = StartServer(&log);
  server->SetSkeleton(R"({"version":1,"type":"skeleton"})", "");
  WsClient slow(server->port()), reader(server->port());
  ASSERT_TRUE(WaitFor([&] { return server->stats().clients == 2; }));
  EXPECT_EQ(nlohmann::json::parse(reader.Read())["type"], "skeleton");
  // 64 kB messages, far more than the socket buffers hold: the slow client's queue fills.
  const std::string pad(64 * 1024, ' ');
  const int n = 400;
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < n; ++k) server->Publish(R"({"version":1,"type":"pose","seq":)" + std::to_string(k) + ",\"pad\":\"" + pad + "\"}");
  const double publish_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(publish_ms, 400.0) << "Publish waited for the network";
  // The reader gets messages in increasing order, ending with the newest.
  int last = -1;
  while (last < n - 1) {
    const int seq = nlohmann::json::parse(reader.Read())["seq"];
    EXPECT_GT(seq, last);
    last = seq;
  }
  ASSERT_TRUE(WaitFor([&] { return server->stats().messages_dropped > 0; }));
  const WsServerStats st = server->stats();
  EXPECT_GT(st.messages_dropped, n / 2) << "the slow client's stale frames are dropped, not queued";
  EXPECT_EQ(st.clients, 2);
}

TEST(WsServer, AClientThatLeavesIsForgotten) {
  Log log;
  auto server = StartServer(&log);
  {
    WsClient c(server->port());
    ASSERT_TRUE(WaitFor([&] { return server->stats().clients == 1; }));
    c.stream().close(test::websocket::close_code::normal);
  }
  ASSERT_TRUE(WaitFor([&] { return server->stats().clients == 0; }));
  {
    WsClient gone(server->port());  // and one that vanishes without a close
    ASSERT_TRUE(WaitFor([&] { return server->stats().clients == 1; }));
  }
  for (int k = 0; k < 50; ++k) server->Publish(Pose(k));
  ASSERT_TRUE(WaitFor([&] { return server->stats().clients == 0; }));
  EXPECT_TRUE(log.Has("closed the stream"));
  EXPECT_EQ(server->stats().clients_dropped, 0);
}

TEST(WsServer, ClientsThatSendGarbageAreDroppedWithTheReasonLogged) {
  Log log;
  WsServerOptions o;
  auto server = StartServer(&log);
  const struct {
    std::string text;
    bool binary;
    const char* reason;
    test::websocket::close_code code = test::websocket::close_code::policy_error;
  } cases[] = {
      {"garbage", false, "not JSON"},
      {"[1,2]", false, "not an object"},
      {R"({"type":"hello"})", false, "\"version\": 1"},
      {R"({"version":1,"type":"pose"})", false, "is not \"hello\""},
      {"\x01\x02", true, "a binary message"},
      {std::string(5000, 'x'), false, "over 4096 bytes", test::websocket::close_code::too_big},  // Beast's own close
  };
  WsClient good(server->port());
  for (const auto& c : cases) {
    WsClient bad(server->port());
    bad.Send(c.text, c.binary);
    try {
      for (;;) bad.Read();
    } catch (const boost::system::system_error& e) {
      EXPECT_EQ(e.code(), test::websocket::error::closed) << c.reason << ": " << e.what();
    }
    EXPECT_EQ(bad.reason().code, c.code) << c.reason;
    EXPECT_TRUE(WaitFor([&] { return log.Has(c.reason); })) << c.reason;
  }
  ASSERT_TRUE(WaitFor([&] { return server->stats().clients == 1; }));
  EXPECT_EQ(server->stats().clients_dropped, 6);
  server->Publish(Pose(7));  // the well-behaved client still gets the stream
  EXPECT_EQ(nlohmann::json::parse(good.Read())["seq"], 7);
}

TEST(WsServer, HostOriginAndPathsAreChecked) {
  Log log;
  auto server = StartServer(&log);
  const int port = server->port();
  const std::string host = "127.0.0.1:" + std::to_string(port);
  std::string body;
  EXPECT_EQ(test::HttpGet(port, "/", host, &body), 200);
  EXPECT_NE(body.find("live.bundle.js"), std::string::npos);
  EXPECT_EQ(test::HttpGet(port, "/live.bundle.js", "localhost:" + std::to_string(port)), 200);
  EXPECT_EQ(test::HttpGet(port, "/", "example.com"), 403);
  EXPECT_EQ(test::HttpGet(port, "/../CMakeLists.txt", host), 404);
  EXPECT_EQ(test::HttpGet(port, "/%2e%2e/CMakeLists.txt", host), 404);
  EXPECT_EQ(test::HttpGet(port, "/.hidden", host), 404);
  EXPECT_EQ(test::HttpGet(port, "/avatar.glb", host), 503);  // before the first frame
  EXPECT_EQ(test::HttpGet(port, "/avatar/x.glb", host), 404);  // no --avatar
  EXPECT_THROW(WsClient(port, "http://evil.example"), boost::system::system_error);
  EXPECT_TRUE(WaitFor([&] { return log.Has("refused a stream connection from the page of http://evil.example"); }));
}

TEST(WsServer, APortInUseIsAnErrorNamingIt) {
  Log log;
  auto first = StartServer(&log);
  WsServerOptions o;
  o.port = first->port();
  auto second = WsServer::Start(o);
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.status().message().find("127.0.0.1:" + std::to_string(first->port())), std::string::npos) << second.status().message();
  EXPECT_NE(second.status().message().find("in use"), std::string::npos) << second.status().message();
}

TEST(VmcSender, TheDestinationIsCheckedAtOnce) {
  for (const char* bad : {"39539", ":39539", "host:", "host:0", "host:70000", "host:12x"}) {
    auto s = VmcSender::Open(bad);
    ASSERT_FALSE(s.ok()) << bad;
    EXPECT_EQ(s.status().code(), StatusCode::kInvalidArgument) << bad;
    EXPECT_NE(s.status().message().find("HOST:PORT"), std::string::npos) << s.status().message();
  }
  auto unresolved = VmcSender::Open("no-such-host.invalid:39539");
  ASSERT_FALSE(unresolved.ok());
  EXPECT_EQ(unresolved.status().code(), StatusCode::kIoError);
  EXPECT_NE(unresolved.status().message().find("cannot resolve 'no-such-host.invalid'"), std::string::npos) << unresolved.status().message();
  auto local = VmcSender::Open("127.0.0.1:39539");  // nothing need listen: UDP cannot tell
  ASSERT_TRUE(local.ok()) << local.status().message();
  EXPECT_FALSE((*local)->has_skeleton());
}

}  // namespace
}  // namespace geomocap::live
