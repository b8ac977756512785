// Server: the libwebsockets server behind `vicinity serve`: one vhost on --listen, the WebSocket
// sessions on /ws, static files from --web, GET /metrics, and the REST API under /api/v1/.
// Everything here runs on the one service thread (run()), which never renders, loads or bakes
// (its one store access is a read for UseTextures, which waits at most for a commit in progress):
// sessions' renders go to the RenderScheduler, REST requests (collected here, body and all) to
// a few WorkerThreads running api::RestApi, and bake progress is read from the job store by a
// thread of its own. Each of them hands its result back under results_mutex_ and wakes the loop
// with lws_cancel_service(), whose LWS_CALLBACK_EVENT_WAIT_CANCELLED writes REST responses,
// pushes progress to the sessions and asks for writable callbacks for the sessions with output.
// Per-server state is this object, reached from callbacks as the context's user pointer;
// per-connection state lives in maps keyed by wsi (service thread only).
#pragma once

#include <libwebsockets.h>

#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "api/RestApi.h"
#include "catalog/SceneCatalog.h"
#include "jobs/JobStore.h"
#include "live/LiveBakeService.h"

#include "net/LwsContext.h"
#include "session/Metrics.h"
#include "session/RenderScheduler.h"
#include "net/ServerConfig.h"
#include "session/Session.h"
#include "net/WorkerThreads.h"

namespace vicinity::net {

class Server {
 public:
  // Sessions start on `initial` (one of `scenes`); `jobs` is the bake queue the REST API and
  // UseTextures use (its runner is the caller's; `job_submitted` wakes it). Throws InputError
  // for a configuration the security defaults refuse (a non-loopback address without a token,
  // a missing --web directory) or an address it cannot listen on.
  Server(SceneCatalog& scenes, std::shared_ptr<const CatalogScene> initial, JobStore& jobs,
         std::function<void()> job_submitted, ServerConfig config);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  int port() const { return port_; }
  // The service loop (call from one thread); returns after stop().
  void run();
  // Any thread (e.g. the signal-waiting thread); not from a signal handler.
  void stop();

  const session::Metrics& metrics() const { return metrics_; }

 private:
  struct Connection {
    std::shared_ptr<session::Session> session;
    std::string rx;           // the message being reassembled from its fragments
    std::size_t rx_total = 0; // its size so far, also once it is being discarded
  };
  // A response waiting for its writable callbacks: the headers first, then the body (or the
  // file, which lws streams by itself).
  struct HttpReply {
    api::HttpResponse response;
    bool headers_sent = false;
    bool close_after = false;  // close the connection once written (an undrainable body follows)
  };
  // A REST request being received (its body arrives in LWS_CALLBACK_HTTP_BODY fragments) or
  // being handled on a worker; `serial` tells its response from one for an earlier connection
  // that had the same wsi.
  struct RestRequest {
    std::uint64_t serial = 0;
    api::HttpRequest request;
    std::uint64_t body_bytes = 0;  // received so far, also beyond the limit (those are dropped)
    bool dispatched = false;
  };
  struct RestResult {
    lws* wsi;
    std::uint64_t serial;
    api::HttpResponse response;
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
  int begin_rest(lws* wsi, const std::string& path);
  int on_http_body(lws* wsi, const void* in, std::size_t len);
  void dispatch_rest(lws* wsi);
  void reply(lws* wsi, api::HttpResponse response, bool close_after = false);
  // Results of the REST workers and the progress thread (EVENT_WAIT_CANCELLED).
  void deliver_results();
  // GET /metrics: the counters, and the gauges read now (queue depth, sessions' frames, process).
  std::string metrics_text();
  void watch_progress();  // the progress thread

  SceneCatalog& scenes_;
  std::shared_ptr<const CatalogScene> initial_scene_;
  JobStore& jobs_;
  ServerConfig config_;
  api::RestApi api_;
  std::filesystem::path web_root_;
  session::Metrics metrics_;
  session::RenderScheduler scheduler_;
  std::atomic<bool> stop_{false};
  std::uint64_t next_session_id_ = 1;
  std::unordered_map<lws*, Connection> connections_;
  std::unordered_map<lws*, HttpReply> replies_;
  std::unordered_map<lws*, RestRequest> rest_;
  std::uint64_t next_rest_serial_ = 1;
  session::SessionContext session_context_;

  // Handed from other threads to the service thread.
  std::mutex results_mutex_;
  std::vector<RestResult> rest_results_;
  std::vector<std::string> progress_messages_;  // serialized ServerMessage{bake_progress, series_steps}

  // The progress thread: polls the job store twice a second, and the series served with
  // --follow for appended steps (SeriesSteps to every session).
  std::mutex progress_mutex_;
  std::condition_variable progress_stop_;
  bool progress_stopping_ = false;
  std::thread progress_thread_;
  std::vector<unsigned char> write_buffer_;  // LWS_PRE + one fragment
  lws_protocols protocols_[2]{};
  int port_ = 0;
  // Joined by the destructor before the context goes: their tasks wake it.
  std::unique_ptr<WorkerThreads> rest_workers_;
  // Live AO (config_.live): its bake thread wakes the loop through the waker, which the
  // destructor clears before the context goes; the service itself goes after the sessions.
  struct LoopWaker {
    std::mutex mutex;
    lws_context* context = nullptr;
    void wake() {
      const std::lock_guard lock(mutex);
      if (context) lws_cancel_service(context);
    }
  };
  std::shared_ptr<LoopWaker> live_waker_ = std::make_shared<LoopWaker>();
  std::unique_ptr<LiveBakeService> live_;
  // Last member: destroyed first, while the maps its CLOSED callbacks touch still exist.
  std::unique_ptr<LwsContext> context_;
};

}  // namespace vicinity::net
