#include "tools/console/http_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "protocol/net_config.h"

namespace glcave::console {
namespace {

void setNonBlocking(int fd) {
  fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
}

std::string head(int status, const std::string& type, size_t length, bool stream,
                 const std::vector<std::pair<std::string, std::string>>& extra) {
  std::string h = "HTTP/1.1 " + std::to_string(status) + " " + reasonPhrase(status) + "\r\n";
  h += "Content-Type: " + type + "\r\n";
  h += "Cache-Control: no-store\r\n";
  h += "X-Content-Type-Options: nosniff\r\n";
  if (stream)
    h += "Connection: keep-alive\r\n";
  else
    h += "Content-Length: " + std::to_string(length) + "\r\nConnection: close\r\n";
  for (auto& [k, v] : extra) h += k + ": " + v + "\r\n";
  return h + "\r\n";
}

}  // namespace

std::string errorResponseText(int status, const std::string& why) {
  return std::to_string(status) + " " + reasonPhrase(status) + ": " + why + "\n";
}

std::unique_ptr<HttpServer> HttpServer::open(const std::string& address, ServerLimits limits,
                                             Handler handler, std::string* err) {
  auto hp = parseHostPort(address);
  if (!hp) {
    *err = "console address '" + address + "' is not a.b.c.d:port";
    return nullptr;
  }
  int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    *err = std::string("socket: ") + std::strerror(errno);
    return nullptr;
  }
  int one = 1;
  setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(hp->port);
  sa.sin_addr.s_addr = htonl(hp->addr_host);
  if (bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) < 0 || listen(fd, 64) < 0) {
    *err = "console: cannot listen on " + address + ": " + std::strerror(errno);
    ::close(fd);
    return nullptr;
  }
  socklen_t len = sizeof sa;
  getsockname(fd, reinterpret_cast<sockaddr*>(&sa), &len);
  setNonBlocking(fd);
  std::unique_ptr<HttpServer> s(new HttpServer());
  s->listen_fd_ = fd;
  s->port_ = ntohs(sa.sin_port);
  s->address_ = formatIpv4(hp->addr_host) + ":" + std::to_string(s->port_);
  s->loopback_ = (hp->addr_host >> 24) == 127;
  s->limits_ = limits;
  s->handler_ = std::move(handler);
  return s;
}

HttpServer::~HttpServer() {
  for (auto& c : conns_) ::close(c->fd);
  if (listen_fd_ >= 0) ::close(listen_fd_);
}

size_t HttpServer::streams() const {
  return static_cast<size_t>(
      std::count_if(conns_.begin(), conns_.end(), [](auto& c) { return c->stream; }));
}

size_t HttpServer::addPollFds(std::vector<pollfd>& fds) const {
  fds.push_back({listen_fd_, POLLIN, 0});
  for (auto& c : conns_) {
    short ev = POLLIN;
    if (c->out_off < c->out.size()) ev |= POLLOUT;
    fds.push_back({c->fd, ev, 0});
  }
  return conns_.size() + 1;
}

int HttpServer::timeoutMs(int64_t now_ms) const {
  int64_t best = -1;
  for (auto& c : conns_)
    if (!c->stream && (best < 0 || c->deadline_ms < best)) best = c->deadline_ms;
  if (best < 0) return -1;
  return static_cast<int>(std::max<int64_t>(0, best - now_ms));
}

void HttpServer::acceptAll(int64_t now_ms) {
  for (;;) {
    int fd = accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;  // EAGAIN, or an error the next poll retries
    ++stats_.accepted;
    if (conns_.size() >= static_cast<size_t>(limits_.max_connections)) {
      ++stats_.refused_full;
      std::string body = errorResponseText(503, "too many connections");
      std::string r = head(503, "text/plain; charset=utf-8", body.size(), false, {}) + body;
      (void)!send(fd, r.data(), r.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      ::close(fd);
      continue;
    }
    auto c = std::make_unique<Conn>(limits_.http);
    c->fd = fd;
    c->deadline_ms = now_ms + limits_.request_timeout_ms;
    conns_.push_back(std::move(c));
  }
}

void HttpServer::respond(Conn& c, const HttpResponse& r) {
  ++stats_.responses;
  if (r.event_stream && r.status == 200) {
    if (streams() >= static_cast<size_t>(limits_.max_streams)) {
      ++stats_.refused_full;
      respond(c, {503,
                  "text/plain; charset=utf-8",
                  errorResponseText(503, "too many event streams open"),
                  {},
                  false});
      return;
    }
    c.out = head(200, "text/event-stream", 0, true, r.headers) + r.body;
    c.stream = true;
  } else {
    c.out = head(r.status, r.content_type, r.body.size(), false, r.headers) + r.body;
    c.closing = true;
  }
  c.out_off = 0;
  flush(c);
}

void HttpServer::onReadable(Conn& c) {
  char buf[4096];
  for (;;) {
    ssize_t n = recv(c.fd, buf, sizeof buf, 0);
    if (n == 0) {  // the peer closed
      c.closing = true;
      c.out.clear();
      c.out_off = 0;
      return;
    }
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK) {
        c.closing = true;
        c.out.clear();
        c.out_off = 0;
      }
      return;
    }
    if (c.stream || c.closing) continue;  // a stream's client has nothing more to say
    auto res = c.parser.feed(std::string_view(buf, static_cast<size_t>(n)));
    if (res == HttpRequestParser::Result::kError) {
      ++stats_.bad_requests;
      respond(c, {c.parser.errorStatus(),
                  "text/plain; charset=utf-8",
                  errorResponseText(c.parser.errorStatus(), c.parser.errorText()),
                  {},
                  false});
      return;
    }
    if (res == HttpRequestParser::Result::kDone) {
      HttpResponse r;
      try {
        r = handler_(c.parser.request());
      } catch (const std::exception& e) {
        r = {500, "text/plain; charset=utf-8", errorResponseText(500, e.what()), {}, false};
      }
      respond(c, r);
      return;
    }
  }
}

void HttpServer::flush(Conn& c) {
  while (c.out_off < c.out.size()) {
    ssize_t n =
        send(c.fd, c.out.data() + c.out_off, c.out.size() - c.out_off, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK) {
        c.closing = true;
        c.out.clear();
        c.out_off = 0;
      }
      return;
    }
    c.out_off += static_cast<size_t>(n);
  }
  c.out.clear();
  c.out_off = 0;
}

void HttpServer::closeConn(size_t i) {
  // Read what the client still sent, so closing does not reset the connection (an RST can
  // destroy the reply before the client read it).
  char buf[4096];
  for (int k = 0; k < 16 && recv(conns_[i]->fd, buf, sizeof buf, MSG_DONTWAIT) > 0; ++k) {
  }
  ::close(conns_[i]->fd);
  conns_.erase(conns_.begin() + static_cast<ptrdiff_t>(i));
}

void HttpServer::handle(const std::vector<pollfd>& fds, size_t first, int64_t now_ms) {
  size_t n = conns_.size();  // the connections polled (new ones come after them)
  for (size_t k = 0; k < n && first + 1 + k < fds.size(); ++k) {
    Conn& c = *conns_[k];
    short re = fds[first + 1 + k].revents;
    if (re & (POLLERR | POLLNVAL)) {
      c.closing = true;
      c.out.clear();
      c.out_off = 0;
      continue;
    }
    if (re & (POLLIN | POLLHUP)) onReadable(c);
    if (re & POLLOUT) flush(c);
  }
  for (size_t k = conns_.size(); k-- > 0;) {
    Conn& c = *conns_[k];
    if (!c.stream && !c.closing && now_ms >= c.deadline_ms) {
      ++stats_.timeouts;
      respond(c, {408,
                  "text/plain; charset=utf-8",
                  errorResponseText(408, "request not complete within " +
                                             std::to_string(limits_.request_timeout_ms) + " ms"),
                  {},
                  false});
    }
    // A closing connection whose reply cannot be written within the deadline is dropped.
    bool written = c.out_off >= c.out.size();
    if (c.closing && (written || now_ms >= c.deadline_ms + limits_.request_timeout_ms)) {
      if (written) shutdown(c.fd, SHUT_WR);
      closeConn(k);
    }
  }
  if (fds.size() > first && (fds[first].revents & POLLIN)) acceptAll(now_ms);
}

std::string HttpServer::sseEvent(const std::string& event, const std::string& data) {
  std::string s = "event: " + event + "\n";
  size_t at = 0;
  for (;;) {
    size_t nl = data.find('\n', at);
    s += "data: " + data.substr(at, nl == std::string::npos ? std::string::npos : nl - at) + "\n";
    if (nl == std::string::npos) break;
    at = nl + 1;
  }
  return s + "\n";
}

void HttpServer::broadcast(const std::string& event, const std::string& data) {
  std::string msg = sseEvent(event, data);
  for (auto& c : conns_) {
    if (!c->stream || c->closing) continue;
    if (c->out.size() - c->out_off + msg.size() > limits_.max_backlog) {
      ++stats_.slow_streams;
      c->closing = true;
      c->out.clear();
      c->out_off = 0;
      continue;
    }
    c->out += msg;
    flush(*c);
  }
}

}  // namespace glcave::console
