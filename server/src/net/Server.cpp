#include "net/Server.h"

#include <cstring>

#include "base/InputError.h"
#include "catalog/StepCache.h"
#include "session/BakeProgressFeed.h"
#include "session/WelcomeMessage.h"
#include "net/TokenCheck.h"

namespace vicinity::net {

Server::Server(SceneCatalog& scenes, std::shared_ptr<const CatalogScene> initial, JobStore& jobs,
               std::function<void()> job_submitted, ServerConfig config)
    : scenes_(scenes), initial_scene_(std::move(initial)), jobs_(jobs), config_(std::move(config)),
      api_(scenes_, jobs_, std::move(job_submitted)), scheduler_(config_.threads),
      session_context_{scenes_, &jobs_, config_.session, metrics_, nullptr, &scheduler_.queued()}, write_buffer_(LWS_PRE + session::kFragmentBytes) {
  if (!is_loopback(config_.host) && config_.token.empty())
    throw InputError(InputLocation{"--listen", std::nullopt, std::nullopt, "listen"},
                     "refusing to listen on " + config_.host +
                         " without --token: anyone who can reach it could use the server");
  std::error_code ec;
  web_root_ = std::filesystem::canonical(config_.web_dir, ec);
  if (ec || !std::filesystem::is_directory(web_root_))
    throw InputError(InputLocation{config_.web_dir.string(), std::nullopt, std::nullopt, "web"}, "not a directory (--web)");

  protocols_[0].name = "vicinity.v1";
  protocols_[0].callback = &Server::callback;
  protocols_[0].per_session_data_size = 0;  // per-connection state: connections_ / replies_
  protocols_[0].rx_buffer_size = 64 * 1024;

  lws_set_log_level(LLL_ERR | LLL_WARN, nullptr);
  lws_context_creation_info info;
  std::memset(&info, 0, sizeof info);
  info.port = config_.port;
  // lws takes an address or an interface name; "localhost" is neither.
  if (config_.host == "localhost") config_.host = "127.0.0.1";
  info.iface = config_.host.c_str();
  info.protocols = protocols_;
  info.user = this;
  info.vhost_name = "vicinity";
  info.count_threads = 1;
  info.pt_serv_buf_size = 64 * 1024;
  if (config_.host.find(':') == std::string::npos) info.options |= LWS_SERVER_OPTION_DISABLE_IPV6;
  // Cannot listen (address in use, not on this machine): the user's --listen, so an InputError.
  const auto cannot_listen = [&] {
    return InputError(InputLocation{"--listen", std::nullopt, std::nullopt, "listen"},
                      "cannot listen on " + config_.host + ":" + std::to_string(config_.port) +
                          " (address in use or not available)");
  };
  try {
    context_ = std::make_unique<LwsContext>(info);
  } catch (const std::runtime_error&) {
    throw cannot_listen();
  }
  lws_vhost* vhost = lws_get_vhost_by_name(context_->get(), "vicinity");
  port_ = vhost ? lws_get_vhost_listen_port(vhost) : 0;
  // lws creates the context even when the listening socket failed (address in use, no such
  // address); it only logs. A server that cannot listen must not pretend to.
  if (port_ <= 0) throw cannot_listen();
  // Two: a slow request (loading a large scene) leaves one for the quick ones.
  rest_workers_ = std::make_unique<WorkerThreads>(2);
  live_waker_->context = context_->get();
  if (config_.session.live.enabled) {
    live_ = std::make_unique<LiveBakeService>(config_.session.live, &jobs_, [waker = live_waker_] { waker->wake(); });
    session_context_.live = live_.get();
  }
  for (const auto& series : scenes_.series_list()) series->set_on_ready([waker = live_waker_] { waker->wake(); });
  progress_thread_ = std::thread([this] { watch_progress(); });
}

Server::~Server() {
  {
    const std::lock_guard lock(progress_mutex_);
    progress_stopping_ = true;
  }
  progress_stop_.notify_all();
  progress_thread_.join();
  rest_workers_.reset();  // finishes the requests in flight; they wake this context
  for (auto& [wsi, c] : connections_) c.session->close();
  scheduler_.wait();  // a render in flight still calls lws_cancel_service on this context
  {
    const std::lock_guard lock(live_waker_->mutex);
    live_waker_->context = nullptr;
  }
  context_.reset();
  connections_.clear();  // the sessions' live views go before the live service
  live_.reset();
}

void Server::watch_progress() {
  session::BakeProgressFeed feed(jobs_);
  std::unique_lock lock(progress_mutex_);
  while (!progress_stop_.wait_for(lock, std::chrono::milliseconds(500), [&] { return progress_stopping_; })) {
    lock.unlock();
    std::vector<std::string> messages;
    try {
      const auto now_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                              std::chrono::system_clock::now().time_since_epoch()).count();
      for (const v1::BakeProgress& p : feed.poll(now_ms)) {
        v1::ServerMessage m;
        *m.mutable_bake_progress() = p;
        messages.push_back(m.SerializeAsString());
      }
    } catch (const std::exception& e) {
      lwsl_err("vicinity serve: reading bake progress: %s\n", e.what());  // e.g. SQLite busy; next poll
    }
    for (const auto& series : scenes_.series_list()) {
      if (!series->config().follow) continue;
      try {
        if (const auto m = session::follow_series(*series)) {
          if (!m->series_steps().message().empty())
            lwsl_warn("vicinity serve: %s\n", m->series_steps().message().c_str());
          messages.push_back(m->SerializeAsString());
        }
      } catch (const std::exception& e) {
        lwsl_err("vicinity serve: following %s: %s\n", series->id().c_str(), e.what());  // next poll tries again
      }
    }
    if (!messages.empty()) {
      {
        const std::lock_guard results(results_mutex_);
        for (std::string& m : messages) progress_messages_.push_back(std::move(m));
      }
      lws_cancel_service(context_->get());
    }
    lock.lock();
  }
}

void Server::deliver_results() {
  std::vector<RestResult> rest;
  std::vector<std::string> progress;
  {
    const std::lock_guard lock(results_mutex_);
    rest.swap(rest_results_);
    progress.swap(progress_messages_);
  }
  for (RestResult& r : rest) {
    const auto it = rest_.find(r.wsi);
    if (it == rest_.end() || it->second.serial != r.serial) continue;  // the client hung up meanwhile
    rest_.erase(it);
    reply(r.wsi, std::move(r.response));
  }
  for (const std::string& m : progress)
    for (auto& [w, c] : connections_) c.session->push(m);
}

void Server::stop() {
  stop_ = true;
  if (context_) lws_cancel_service(context_->get());
}

void Server::run() {
  while (!stop_.load()) {
    if (lws_service(context_->get(), 0) < 0) break;
  }
}

int Server::callback(lws* wsi, lws_callback_reasons reason, void*, void* in, std::size_t len) {
  auto* self = static_cast<Server*>(lws_context_user(lws_get_context(wsi)));
  if (!self) return 0;
  // Nothing may unwind through libwebsockets' C frames: anything unexpected closes this one
  // connection and the server keeps serving the others.
  try {
    return self->on_event(wsi, reason, in, len);
  } catch (const std::exception& e) {
    lwsl_err("vicinity serve: %s\n", e.what());
    return -1;
  }
}

int Server::on_event(lws* wsi, lws_callback_reasons reason, void* in, std::size_t len) {
  switch (reason) {
    case LWS_CALLBACK_HTTP_CONFIRM_UPGRADE:
      return on_confirm_upgrade(wsi);
    case LWS_CALLBACK_ESTABLISHED:
      on_established(wsi);
      return 0;
    case LWS_CALLBACK_RECEIVE:
      return on_receive(wsi, in, len);
    case LWS_CALLBACK_SERVER_WRITEABLE:
      return on_writable(wsi);
    case LWS_CALLBACK_TIMER: {
      const auto it = connections_.find(wsi);
      if (it == connections_.end()) return 0;
      it->second.session->on_timer(session::Clock::now());
      pump(wsi, it->second);
      return 0;
    }
    case LWS_CALLBACK_CLOSED: {
      const auto it = connections_.find(wsi);
      if (it == connections_.end()) return 0;
      it->second.session->close();
      connections_.erase(it);
      metrics_.sessions.fetch_sub(1, std::memory_order_relaxed);
      return 0;
    }
    case LWS_CALLBACK_EVENT_WAIT_CANCELLED:
      // A render, a REST request or a progress poll finished (or stop()): responses are written,
      // every session with output gets a writable callback, and one whose render produced
      // nothing may start its next.
      deliver_results();
      for (auto& [w, c] : connections_) {
        c.session->on_live_progress(session::Clock::now());
        c.session->on_step_ready(session::Clock::now());
        pump(w, c);
      }
      return 0;
    case LWS_CALLBACK_HTTP:
      return on_http(wsi, static_cast<const char*>(in));
    case LWS_CALLBACK_HTTP_BODY:
      return on_http_body(wsi, in, len);
    case LWS_CALLBACK_HTTP_BODY_COMPLETION:
      dispatch_rest(wsi);
      return 0;
    case LWS_CALLBACK_HTTP_WRITEABLE:
      return on_http_writable(wsi);
    case LWS_CALLBACK_HTTP_FILE_COMPLETION:
      // A file (static, or a bake result) has been sent. Without this the connection never ends
      // its transaction, and a keep-alive client's next request on it (browsers reuse
      // connections for a page's scripts and styles) gets the previous headers and no body.
      return lws_http_transaction_completed(wsi) ? -1 : 0;
    case LWS_CALLBACK_CLOSED_HTTP:
    case LWS_CALLBACK_HTTP_DROP_PROTOCOL:
      replies_.erase(wsi);
      rest_.erase(wsi);
      return 0;
    default:
      return 0;
  }
}

namespace {

// A refused upgrade. Written as raw HTTP/1.1: lws 4.1's status helpers answer an upgrade
// request as HTTP/1.0, which WebSocket clients reject as malformed instead of reporting the code.
int refuse_upgrade(lws* wsi, int status, const char* reason, const std::string& detail) {
  const std::string body = "{\"type\": \"about:blank\", \"title\": \"" + std::string(reason) + "\", \"status\": " +
                           std::to_string(status) + ", \"detail\": \"" + detail + "\"}\n";
  std::string response = "HTTP/1.1 " + std::to_string(status) + " " + reason +
                         "\r\ncontent-type: application/problem+json\r\ncontent-length: " + std::to_string(body.size()) +
                         "\r\nconnection: close\r\n" + (status == 401 ? "www-authenticate: Bearer\r\n" : "") + "\r\n" + body;
  std::vector<unsigned char> buf(LWS_PRE + response.size());
  std::memcpy(buf.data() + LWS_PRE, response.data(), response.size());
  lws_write(wsi, buf.data() + LWS_PRE, response.size(), LWS_WRITE_HTTP_FINAL);
  return 1;
}

}  // namespace

int Server::on_confirm_upgrade(lws* wsi) {
  char uri[256] = {0};
  if (lws_hdr_copy(wsi, uri, sizeof uri, WSI_TOKEN_GET_URI) < 0 || std::strcmp(uri, "/ws") != 0)
    return refuse_upgrade(wsi, 404, "Not Found", "WebSocket sessions are on /ws");
  if (!request_authorized(wsi))
    return refuse_upgrade(wsi, 401, "Unauthorized", "this server needs its token: Authorization: Bearer T, or ?token=T");
  if (static_cast<int>(connections_.size()) >= config_.max_sessions)
    return refuse_upgrade(wsi, 503, "Service Unavailable", "the server has its maximum number of sessions (--max-sessions)");
  return 0;
}

void Server::on_established(lws* wsi) {
  lws_context* context = context_ ? context_->get() : lws_get_context(wsi);
  Connection c;
  const auto wake = [context] { lws_cancel_service(context); };  // from a render worker
  c.session = std::make_shared<session::Session>(next_session_id_++, session_context_, initial_scene_, wake);
  connections_.emplace(wsi, std::move(c));
  metrics_.sessions.fetch_add(1, std::memory_order_relaxed);
  metrics_.sessions_total.fetch_add(1, std::memory_order_relaxed);
}

int Server::on_receive(lws* wsi, const void* in, std::size_t len) {
  const auto it = connections_.find(wsi);
  if (it == connections_.end()) return -1;
  Connection& c = it->second;
  c.rx_total += len;
  if (c.rx_total <= config_.session.max_message_bytes) c.rx.append(static_cast<const char*>(in), len);
  else c.rx.clear();  // discarded as it arrives: an oversized message never costs more than the limit
  if (!lws_is_final_fragment(wsi) || lws_remaining_packet_payload(wsi) != 0) return 0;
  const session::Clock::time_point now = session::Clock::now();
  if (c.rx_total > config_.session.max_message_bytes) c.session->on_oversized(c.rx_total);
  else c.session->on_message(c.rx, now);
  c.rx.clear();
  c.rx_total = 0;
  pump(wsi, c);
  return 0;
}

void Server::pump(lws* wsi, Connection& c) {
  const session::Clock::time_point now = session::Clock::now();
  if (auto job = c.session->take_job(now)) {
    std::shared_ptr<session::Session> session = c.session;
    scheduler_.submit([session, job = std::move(*job)] { session->run(job); });
  }
  if (const auto due = c.session->refine_due(now)) lws_set_timer_usecs(wsi, static_cast<lws_usec_t>(due->count()));
  if (c.session->has_output() || c.session->close_after_flush()) lws_callback_on_writable(wsi);
}

int Server::on_writable(lws* wsi) {
  const auto it = connections_.find(wsi);
  if (it == connections_.end()) return -1;
  Connection& c = it->second;
  const auto w = c.session->next_write();
  if (!w) {
    if (c.session->close_after_flush()) {
      static constexpr char kReason[] = "protocol version not supported";
      lws_close_reason(wsi, LWS_CLOSE_STATUS_POLICY_VIOLATION, reinterpret_cast<unsigned char*>(const_cast<char*>(kReason)),
                       sizeof kReason - 1);
      return -1;
    }
    return 0;
  }
  std::memcpy(write_buffer_.data() + LWS_PRE, w->data.data(), w->data.size());
  int flags = w->first ? LWS_WRITE_BINARY : LWS_WRITE_CONTINUATION;
  if (!w->last) flags |= LWS_WRITE_NO_FIN;
  const int n = lws_write(wsi, write_buffer_.data() + LWS_PRE, w->data.size(), static_cast<lws_write_protocol>(flags));
  if (n < 0 || static_cast<std::size_t>(n) < w->data.size()) return -1;
  c.session->wrote(*w);
  pump(wsi, c);
  return 0;
}

}  // namespace vicinity::net
