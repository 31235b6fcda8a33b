#include "tools/console/http_request.h"

#include <gtest/gtest.h>

namespace glcave::console {
namespace {

using R = HttpRequestParser::Result;

TEST(HttpRequest, ParsesAGetWithQueryAndHeaders) {
  HttpRequestParser p;
  EXPECT_EQ(p.feed("GET /events?token=a%20b&x=1+2&flag HTTP/1.1\r\nHost: 127.0.0.1:8\r\n"
                   "User-Agent:  test \r\n\r\n"),
            R::kDone);
  const auto& r = p.request();
  EXPECT_EQ(r.method, "GET");
  EXPECT_EQ(r.path, "/events");
  EXPECT_EQ(r.param("token"), "a b");
  EXPECT_EQ(r.param("x"), "1 2");
  EXPECT_TRUE(r.hasParam("flag"));
  EXPECT_FALSE(r.hasParam("nope"));
  EXPECT_EQ(r.header("user-agent"), "test");
  EXPECT_EQ(r.header("host"), "127.0.0.1:8");
}

TEST(HttpRequest, AcceptsARequestSplitIntoSingleBytes) {
  std::string req =
      "POST /api/control?action=pause HTTP/1.1\r\nHost: h\r\nContent-Length: 3\r\n\r\nabc";
  HttpRequestParser p;
  for (size_t i = 0; i < req.size(); ++i)
    EXPECT_EQ(p.feed(req.substr(i, 1)), i + 1 == req.size() ? R::kDone : R::kNeedMore) << i;
  EXPECT_EQ(p.request().body, "abc");
}

struct Bad {
  const char* request;
  int status;
  const char* why;
};

class HttpRequestBad : public testing::TestWithParam<Bad> {};

TEST_P(HttpRequestBad, IsRefusedWithItsStatus) {
  HttpRequestParser p;
  EXPECT_EQ(p.feed(GetParam().request), R::kError);
  EXPECT_EQ(p.errorStatus(), GetParam().status) << p.errorText();
  EXPECT_NE(p.errorText().find(GetParam().why), std::string::npos) << p.errorText();
}

INSTANTIATE_TEST_SUITE_P(
    Cases, HttpRequestBad,
    testing::Values(
        Bad{"GET\r\n\r\n", 400, "METHOD TARGET VERSION"},
        Bad{"GET / HTTP/1.1 extra\r\nHost: h\r\n\r\n", 400, "METHOD TARGET VERSION"},
        Bad{"get / HTTP/1.1\r\nHost: h\r\n\r\n", 400, "upper-case"},
        Bad{"GET / HTTP/2.0\r\nHost: h\r\n\r\n", 505, "HTTP version"},
        Bad{"GET / FTP/1.0\r\n\r\n", 400, "not HTTP/x.y"},
        Bad{"GET index.html HTTP/1.1\r\nHost: h\r\n\r\n", 400, "start with '/'"},
        Bad{"GET /a%zz HTTP/1.1\r\nHost: h\r\n\r\n", 400, "percent-escape in the path"},
        Bad{"GET /a?t=%4 HTTP/1.1\r\nHost: h\r\n\r\n", 400, "percent-escape in the query"},
        Bad{"GET /a%00 HTTP/1.1\r\nHost: h\r\n\r\n", 400, "percent-escape"},
        Bad{"GET / HTTP/1.1\r\n\r\n", 400, "without Host"},
        Bad{"GET / HTTP/1.1\r\nHost h\r\n\r\n", 400, "without a name and ':'"},
        Bad{"GET / HTTP/1.1\r\nHo st: h\r\n\r\n", 400, "not a token"},
        Bad{"GET / HTTP/1.1\r\nHost: h\r\n folded\r\n\r\n", 400, "folded"},
        Bad{"GET / HTTP/1.1\r\nHost: h\x01\r\n\r\n", 400, "control character"},
        Bad{"GET / HTTP/1.1\nHost: h\n\n", 400, "bare LF"},
        Bad{"POST / HTTP/1.1\r\nHost: h\r\nContent-Length: 5\r\nContent-Length: 5\r\n\r\n", 400,
            "twice"},
        Bad{"POST / HTTP/1.1\r\nHost: h\r\nContent-Length: -1\r\n\r\n", 400, "not a number"},
        Bad{"POST / HTTP/1.1\r\nHost: h\r\nContent-Length: 999999\r\n\r\n", 413,
            "body of 999999 bytes"},
        Bad{"POST / HTTP/1.1\r\nHost: h\r\nTransfer-Encoding: chunked\r\n\r\n", 501,
            "Transfer-Encoding"}));

TEST(HttpRequest, LongTargetIs414AsSoonAsTheLineShowsIt) {
  HttpRequestParser p;
  std::string req = "GET /" + std::string(3000, 'a');
  EXPECT_EQ(p.feed(req), R::kError);  // no CRLF yet: refused without waiting for the rest
  EXPECT_EQ(p.errorStatus(), 414);
}

TEST(HttpRequest, HeadLargerThanTheLimitIs431AndNeverBuffersMore) {
  HttpLimits l;
  l.max_head = 1024;
  HttpRequestParser p(l);
  EXPECT_EQ(p.feed("GET / HTTP/1.1\r\nHost: h\r\n"), R::kNeedMore);
  R r = R::kNeedMore;
  for (int i = 0; i < 100 && r == R::kNeedMore; ++i)
    r = p.feed("X-Filler: aaaaaaaaaaaaaaaaaaaa\r\n");
  EXPECT_EQ(r, R::kError);
  EXPECT_EQ(p.errorStatus(), 431);
}

TEST(HttpRequest, TooManyHeaderLinesIs431) {
  HttpLimits l;
  l.max_headers = 3;
  HttpRequestParser p(l);
  EXPECT_EQ(p.feed("GET / HTTP/1.1\r\nHost: h\r\nA: 1\r\nB: 2\r\nC: 3\r\n\r\n"), R::kError);
  EXPECT_EQ(p.errorStatus(), 431);
}

TEST(HttpRequest, BinaryGarbageIsA400NotACrash) {
  std::string junk;
  for (int i = 0; i < 5000; ++i) junk.push_back(static_cast<char>((i * 131 + 7) & 0xff));
  HttpRequestParser p;
  EXPECT_EQ(p.feed(junk), R::kError);
  EXPECT_GE(p.errorStatus(), 400);
}

TEST(HttpRequest, PercentDecode) {
  std::string out;
  EXPECT_TRUE(percentDecode("a%41+b", true, &out));
  EXPECT_EQ(out, "aA b");
  EXPECT_TRUE(percentDecode("a+b", false, &out));
  EXPECT_EQ(out, "a+b");
  EXPECT_FALSE(percentDecode("%", false, &out));
  EXPECT_FALSE(percentDecode("%4", false, &out));
  EXPECT_FALSE(percentDecode("%g1", false, &out));
}

}  // namespace
}  // namespace glcave::console
