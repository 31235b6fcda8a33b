// The HTTP server on real loopback sockets, driven by a poll loop on a test thread.
#include "tools/console/http_server.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <thread>

namespace glcave::console {
namespace {

int64_t nowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

class Running {
 public:
  explicit Running(ServerLimits l) {
    std::string err;
    server = HttpServer::open(
        "127.0.0.1:0", l,
        [](const HttpRequest& r) {
          HttpResponse res;
          if (r.path == "/events") {
            res.event_stream = true;
            res.body = HttpServer::sseEvent("hello", "hi");
          } else {
            res.body = "path=" + r.path;
          }
          return res;
        },
        &err);
    EXPECT_TRUE(server) << err;
    thread = std::thread([this] {
      std::vector<pollfd> fds;
      while (!stop) {
        fds.clear();
        server->addPollFds(fds);
        int t = server->timeoutMs(nowMs());
        poll(fds.data(), fds.size(), t < 0 || t > 20 ? 20 : t);
        server->handle(fds, 0, nowMs());
        if (broadcast.exchange(false)) server->broadcast("tick", "1\n2");
        conns = server->connections();
      }
    });
  }
  ~Running() {
    stop = true;
    thread.join();
  }
  std::unique_ptr<HttpServer> server;
  std::atomic<bool> stop{false}, broadcast{false};
  std::atomic<size_t> conns{0};
  std::thread thread;
};

int connectTo(uint16_t port) {
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(port);
  sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval tv{3, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  EXPECT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa), 0);
  return fd;
}

// Reads until the server closes (or `until` appears, or 3 s pass).
std::string readAll(int fd, const std::string& until = "") {
  std::string s;
  char buf[4096];
  for (;;) {
    ssize_t n = recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    s.append(buf, static_cast<size_t>(n));
    if (!until.empty() && s.find(until) != std::string::npos) break;
  }
  return s;
}

std::string exchange(uint16_t port, const std::string& req) {
  int fd = connectTo(port);
  send(fd, req.data(), req.size(), MSG_NOSIGNAL);
  std::string r = readAll(fd);
  close(fd);
  return r;
}

TEST(HttpServer, AnswersAndCloses) {
  Running s({});
  std::string r = exchange(s.server->port(), "GET /x%41 HTTP/1.1\r\nHost: a\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << r;
  EXPECT_NE(r.find("Content-Length: 8\r\n"), std::string::npos) << r;
  EXPECT_NE(r.find("\r\n\r\npath=/xA"), std::string::npos) << r;
  EXPECT_EQ(s.server->address(), "127.0.0.1:" + std::to_string(s.server->port()));
}

TEST(HttpServer, MalformedRequestIs400) {
  Running s({});
  std::string r = exchange(s.server->port(), "GARBAGE\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 400 Bad Request\r\n", 0), 0u) << r;
  EXPECT_NE(r.find("METHOD TARGET VERSION"), std::string::npos) << r;
  r = exchange(s.server->port(), "GET /" + std::string(5000, 'x') + " HTTP/1.1\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 414", 0), 0u) << r.substr(0, 80);
}

TEST(HttpServer, SlowRequestTimesOutWith408) {
  ServerLimits l;
  l.request_timeout_ms = 300;
  Running s(l);
  int fd = connectTo(s.server->port());
  send(fd, "GET / HT", 8, MSG_NOSIGNAL);  // and nothing more
  auto t0 = nowMs();
  std::string r = readAll(fd);
  close(fd);
  EXPECT_EQ(r.rfind("HTTP/1.1 408", 0), 0u) << r;
  EXPECT_LT(nowMs() - t0, 2500);
  EXPECT_EQ(s.server->stats().timeouts, 1u);
}

TEST(HttpServer, ConnectionFloodIsBoundedAndTheServerStillAnswers) {
  ServerLimits l;
  l.max_connections = 8;
  l.request_timeout_ms = 400;
  Running s(l);
  std::vector<int> idle;
  for (int i = 0; i < 40; ++i) idle.push_back(connectTo(s.server->port()));
  // The first 8 are held (idle), the others were answered 503 and closed.
  int refused = 0;
  for (size_t i = 8; i < idle.size(); ++i)
    if (readAll(idle[i]).rfind("HTTP/1.1 503", 0) == 0) ++refused;
  EXPECT_EQ(refused, 32);
  EXPECT_LE(s.conns.load(), 8u);
  // Once the idle ones time out, a normal request is served again.
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  std::string r = exchange(s.server->port(), "GET /ok HTTP/1.0\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 200", 0), 0u) << r;
  for (int fd : idle) close(fd);
}

TEST(HttpServer, EventStreamsGetBroadcastsAndAreLimited) {
  ServerLimits l;
  l.max_streams = 2;
  Running s(l);
  int a = connectTo(s.server->port()), b = connectTo(s.server->port());
  std::string req = "GET /events HTTP/1.1\r\nHost: a\r\n\r\n";
  send(a, req.data(), req.size(), MSG_NOSIGNAL);
  send(b, req.data(), req.size(), MSG_NOSIGNAL);
  std::string ha = readAll(a, "data: hi\n\n"), hb = readAll(b, "data: hi\n\n");
  EXPECT_NE(ha.find("Content-Type: text/event-stream"), std::string::npos) << ha;
  EXPECT_NE(hb.find("event: hello\ndata: hi\n\n"), std::string::npos) << hb;
  // A third stream is refused.
  std::string r = exchange(s.server->port(), req);
  EXPECT_EQ(r.rfind("HTTP/1.1 503", 0), 0u) << r;
  s.broadcast = true;
  EXPECT_NE(readAll(a, "data: 2\n\n").find("event: tick\ndata: 1\ndata: 2\n\n"), std::string::npos);
  close(a);
  close(b);
}

TEST(HttpServer, RefusesABadListenAddress) {
  std::string err;
  EXPECT_FALSE(HttpServer::open("localhost:80", {}, nullptr, &err));
  EXPECT_NE(err.find("not a.b.c.d:port"), std::string::npos) << err;
}

}  // namespace
}  // namespace glcave::console
