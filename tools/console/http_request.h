// An HTTP/1.x request parser with hard limits (docs/console.md "HTTP server"): bytes go in as
// they arrive; the parser says it needs more, has a whole request, or refuses it with the
// status to answer (400 malformed, 413 body too large, 414 target too long, 431 head too
// large, 501 Transfer-Encoding, 505 HTTP version) and one line saying why.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace glcave::console {

struct HttpLimits {
  size_t max_head = 8192;    // request line + headers + blank line
  size_t max_target = 2048;  // request target
  size_t max_headers = 64;   // header lines
  size_t max_body = 1024;    // Content-Length limit (the console's POSTs carry none)
};

struct HttpRequest {
  std::string method;                                      // GET, POST, ...
  std::string target;                                      // as sent: /path?query
  std::string path;                                        // percent-decoded path
  std::string version;                                     // HTTP/1.0 or HTTP/1.1
  std::vector<std::pair<std::string, std::string>> query;  // decoded, in order
  std::map<std::string, std::string> headers;              // names in lower case
  std::string body;

  // The first query value of `name`, or "" if absent.
  std::string param(std::string_view name) const;
  bool hasParam(std::string_view name) const;
  std::string header(std::string_view lower_name) const;
};

// Decodes %XX and (in queries) '+'; false on a malformed escape or a NUL byte.
bool percentDecode(std::string_view in, bool plus_is_space, std::string* out);

class HttpRequestParser {
 public:
  enum class Result { kNeedMore, kDone, kError };
  explicit HttpRequestParser(HttpLimits limits = {}) : limits_(limits) {}

  Result feed(std::string_view bytes);
  Result result() const { return result_; }
  const HttpRequest& request() const { return req_; }
  int errorStatus() const { return error_status_; }
  const std::string& errorText() const { return error_text_; }

 private:
  Result fail(int status, std::string text);
  Result parseHead(std::string_view head);

  HttpLimits limits_;
  std::string buf_;
  size_t head_end_ = 0;  // bytes of the head including the blank line, once found
  size_t body_len_ = 0;
  Result result_ = Result::kNeedMore;
  HttpRequest req_;
  int error_status_ = 0;
  std::string error_text_;
};

const char* reasonPhrase(int status);

}  // namespace glcave::console
