// The live stream's server (`geomocap live`): the page and the pose stream on one port of
// 127.0.0.1, with Boost.Beast (Debian's libboost-dev, header-only: docs/LIVE.md says why).
//
//   GET /                 the live page (live.html of the viewer's folder)
//   GET /NAME             a file directly in the viewer's folder
//   GET /avatar.glb       our avatar, made in memory from the session's skeleton (503 until then)
//   GET /avatar/NAME      the --avatar file
//   GET /stream (Upgrade) the WebSocket of pose messages (pose_message.h)
//
// As `geomocap view`: bound to 127.0.0.1, Host must be 127.0.0.1:PORT or localhost:PORT, and a
// browser's Origin must be this server's (another site's page cannot read the stream), GET
// only, no path leads out of the folder.
//
// Backpressure: Publish never blocks the capture. Each client has a queue of at most
// `queue_messages` messages (the one being written counts); a new message finding it full
// replaces the oldest one not yet being written, which is counted dropped for that client. A
// client that sends anything but a hello message (docs/LIVE.md), a binary or oversized
// message, or breaks the protocol, is dropped and the reason logged. One thread runs the
// network.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "geomocap/core/status.h"

namespace geomocap::live {

struct WsServerOptions {
  int port = 0;  // 0: any free port
  std::filesystem::path viewer_dir;  // live.html, live.bundle.js ...
  std::filesystem::path avatar;      // --avatar FILE; empty: none
  int queue_messages = 2;            // per client, >= 1
  std::size_t max_client_message = 4096;  // bytes
  int max_clients = 64;              // past that, new stream connections are refused (503)
  // Connections and their ends, drops with their reason. Called on the network thread.
  std::function<void(const std::string&)> log;
};

struct WsServerStats {
  long clients = 0;          // connected now
  long clients_total = 0;    // ever connected to /stream
  long clients_ready = 0;    // connected now and said hello (the page does once its avatar is loaded)
  long clients_dropped = 0;  // dropped for a bad message or a protocol error
  long messages_sent = 0;    // written to some client, summed over clients
  long messages_dropped = 0; // stale messages replaced in a client's queue, summed over clients
};

class WsServer {
 public:
  // Binds 127.0.0.1:port and starts the network thread. IoError naming the port when it is in
  // use or cannot be bound.
  static StatusOr<std::unique_ptr<WsServer>> Start(const WsServerOptions& options);
  ~WsServer();  // closes every connection and joins the thread
  WsServer(const WsServer&) = delete;
  WsServer& operator=(const WsServer&) = delete;

  int port() const;
  // The skeleton message every client gets first, and our avatar's GLB bytes (thread-safe; sent
  // at once to the clients already connected).
  void SetSkeleton(std::string message, std::string avatar_glb);
  // One message to every client (thread-safe, never blocks).
  void Publish(std::string message);
  WsServerStats stats() const;

  struct Impl;

 private:
  explicit WsServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace geomocap::live
