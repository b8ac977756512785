// Server: the libwebsockets server behind `vicinity serve`: one vhost on --listen, the WebSocket
// sessions on /ws, static files from --web, GET /metrics, and /api/v1/ (the REST issue's; 404 for
// now). Everything here runs on the one service thread (run()), which never renders: sessions'
// renders go to the RenderScheduler, and a finished render wakes the loop with
// lws_cancel_service(), whose LWS_CALLBACK_EVENT_WAIT_CANCELLED asks for writable callbacks
// for the sessions with output. Per-server state is this object, reached from callbacks as the
// context's user pointer; per-connection state lives in maps keyed by wsi (service thread only).
#pragma once

#include <libwebsockets.h>

#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "net/LwsContext.h"
#include "net/Metrics.h"
#include "net/RenderScheduler.h"
#include "net/ServedScene.h"
#include "net/ServerConfig.h"
#include "net/Session.h"

namespace vicinity::net {

class Server {
 public:
  // Throws InputError for a configuration the security defaults refuse (a non-loopback address
  // without a token, a missing --web directory) or an address it cannot listen on.
  Server(ServedScene& scene, ServerConfig config);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  int port() const { return port_; }
  // The service loop (call from one thread); returns after stop().
  void run();
  // Any thread (e.g. the signal-waiting thread); not from a signal handler.
  void stop();

  const Metrics& metrics() const { return metrics_; }

 private:
  struct Connection {
    std::shared_ptr<Session> session;
    std::string rx;           // the message being reassembled from its fragments
    std::size_t rx_total = 0; // its size so far, also once it is being discarded
  };
  struct HttpReply {
    std::string body;
  };

  static int callback(lws* wsi, lws_callback_reasons reason, void* user, void* in, std::size_t len);
  int on_event(lws* wsi, lws_callback_reasons reason, void* in, std::size_t len);
  // WebSocket
  int on_confirm_upgrade(lws* wsi);
  void on_established(lws* wsi);
  int on_receive(lws* wsi, const void* in, std::size_t len);
  int on_writable(lws* wsi);
  void pump(lws* wsi, Connection& c);
  // HTTP (HttpRoutes.cpp)
  int on_http(lws* wsi, const char* uri);
  int on_http_writable(lws* wsi);
  bool request_authorized(lws* wsi);
  int reply(lws* wsi, unsigned status, const std::string& content_type, std::string body);
  int reply_problem(lws* wsi, unsigned status, const std::string& title, const std::string& detail);

  ServedScene& scene_;
  ServerConfig config_;
  std::filesystem::path web_root_;
  Metrics metrics_;
  RenderScheduler scheduler_;
  std::atomic<bool> stop_{false};
  std::uint64_t next_session_id_ = 1;
  std::unordered_map<lws*, Connection> connections_;
  std::unordered_map<lws*, HttpReply> replies_;
  std::vector<unsigned char> write_buffer_;  // LWS_PRE + one fragment
  lws_protocols protocols_[2]{};
  int port_ = 0;
  // Last member: destroyed first, while the maps its CLOSED callbacks touch still exist.
  std::unique_ptr<LwsContext> context_;
};

}  // namespace vicinity::net
