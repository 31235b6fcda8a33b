// A small HTTP/1.1 server for the operator's console (docs/console.md "HTTP server"): one
// listening socket and its connections, driven by the caller's poll loop (no threads of
// its own). Every request is answered and the connection closed, except event streams
// (Server-Sent Events), which stay open and get whatever broadcast() sends.
//
// Bounded everywhere: at most `max_connections` open sockets (more are answered 503 and
// closed at once), at most `max_streams` event streams, a request must arrive whole within
// `request_timeout_ms` (else 408), request size limits of HttpLimits, and a stream whose
// client reads too slowly (more than `max_backlog` bytes waiting) is closed.
#pragma once

#include <poll.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "tools/console/http_request.h"

namespace glcave::console {

struct HttpResponse {
  int status = 200;
  std::string content_type = "text/plain; charset=utf-8";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
  bool event_stream = false;  // keep the connection as an SSE stream; body is its first bytes
};

struct ServerLimits {
  int max_connections = 32;
  int max_streams = 8;
  int request_timeout_ms = 5000;
  size_t max_backlog = size_t{2} << 20;
  HttpLimits http;
};

struct ServerStats {
  uint64_t accepted = 0;
  uint64_t refused_full = 0;  // 503: too many connections or streams
  uint64_t bad_requests = 0;  // 4xx/5xx from the parser
  uint64_t timeouts = 0;      // 408
  uint64_t slow_streams = 0;  // streams closed for a backlog
  uint64_t responses = 0;
};

class HttpServer {
 public:
  using Handler = std::function<HttpResponse(const HttpRequest&)>;
  // Listens on "a.b.c.d:port" (port 0: a free one). Nullopt-like nullptr with *err on failure.
  static std::unique_ptr<HttpServer> open(const std::string& address, ServerLimits limits,
                                          Handler handler, std::string* err);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  uint16_t port() const { return port_; }
  std::string address() const { return address_; }  // "a.b.c.d:port" actually bound
  bool loopbackOnly() const { return loopback_; }

  // Appends the descriptors to poll; returns how many it appended.
  size_t addPollFds(std::vector<pollfd>& fds) const;
  // Handles what poll reported for the descriptors addPollFds appended at `first`, and
  // request timeouts. `now_ms` is a monotonic clock in milliseconds.
  void handle(const std::vector<pollfd>& fds, size_t first, int64_t now_ms);
  // Milliseconds until the next request deadline (-1: none).
  int timeoutMs(int64_t now_ms) const;
  // Sends one Server-Sent Event to every open stream.
  void broadcast(const std::string& event, const std::string& data);
  // Formats an SSE event (data split on newlines).
  static std::string sseEvent(const std::string& event, const std::string& data);

  size_t connections() const { return conns_.size(); }
  size_t streams() const;
  const ServerStats& stats() const { return stats_; }

 private:
  struct Conn {
    int fd = -1;
    HttpRequestParser parser;
    std::string out;
    size_t out_off = 0;
    int64_t deadline_ms = 0;
    bool stream = false;
    bool closing = false;  // close once `out` is written
    explicit Conn(HttpLimits l) : parser(l) {}
  };
  HttpServer() = default;
  void acceptAll(int64_t now_ms);
  void onReadable(Conn& c);
  void respond(Conn& c, const HttpResponse& r);
  void flush(Conn& c);
  void closeConn(size_t i);

  int listen_fd_ = -1;
  uint16_t port_ = 0;
  std::string address_;
  bool loopback_ = true;
  ServerLimits limits_;
  Handler handler_;
  std::vector<std::unique_ptr<Conn>> conns_;
  ServerStats stats_;
};

std::string errorResponseText(int status, const std::string& why);

}  // namespace glcave::console
