#include "tools/console/http_request.h"

#include <algorithm>
#include <cctype>

namespace glcave::console {
namespace {

bool isTokenChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) ||
         std::string_view("!#$%&'*+-.^_`|~").find(c) != std::string_view::npos;
}

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace

bool percentDecode(std::string_view in, bool plus_is_space, std::string* out) {
  out->clear();
  for (size_t i = 0; i < in.size(); ++i) {
    char c = in[i];
    if (c == '%') {
      if (i + 2 >= in.size()) return false;
      int hi = hexValue(in[i + 1]);
      int lo = hexValue(in[i + 2]);
      if (hi < 0 || lo < 0) return false;
      c = static_cast<char>(hi * 16 + lo);
      i += 2;
    } else if (c == '+' && plus_is_space) {
      c = ' ';
    }
    if (c == '\0') return false;
    out->push_back(c);
  }
  return true;
}

std::string HttpRequest::param(std::string_view name) const {
  for (auto& [k, v] : query)
    if (k == name) return v;
  return "";
}

bool HttpRequest::hasParam(std::string_view name) const {
  return std::any_of(query.begin(), query.end(), [&](auto& kv) { return kv.first == name; });
}

std::string HttpRequest::header(std::string_view lower_name) const {
  auto it = headers.find(std::string(lower_name));
  return it == headers.end() ? "" : it->second;
}

HttpRequestParser::Result HttpRequestParser::fail(int status, std::string text) {
  error_status_ = status;
  error_text_ = std::move(text);
  return result_ = Result::kError;
}

HttpRequestParser::Result HttpRequestParser::feed(std::string_view bytes) {
  if (result_ != Result::kNeedMore) return result_;
  if (head_end_ == 0) {
    size_t old = buf_.size();
    // Never hold more than the largest head plus the largest body.
    size_t cap = limits_.max_head + limits_.max_body;
    buf_.append(bytes.substr(0, std::min(bytes.size(), cap - old)));
    // A target longer than allowed: 414 as soon as the request line shows it.
    std::string_view line(buf_);
    line = line.substr(0, line.find("\r\n"));
    if (size_t sp = line.find(' '); sp != std::string_view::npos) {
      size_t sp2 = line.find(' ', sp + 1);
      size_t tlen = (sp2 == std::string_view::npos ? line.size() : sp2) - sp - 1;
      if (tlen > limits_.max_target)
        return fail(414,
                    "request target longer than " + std::to_string(limits_.max_target) + " bytes");
    }
    size_t end = buf_.find("\r\n\r\n", old >= 3 ? old - 3 : 0);
    if (end == std::string::npos || end + 4 > limits_.max_head) {
      if (buf_.size() >= limits_.max_head)
        return fail(431, "request head larger than " + std::to_string(limits_.max_head) + " bytes");
      // A bare LF where CRLF belongs is refused at once rather than waited on.
      for (size_t i = old; i < buf_.size(); ++i)
        if (buf_[i] == '\n' && (i == 0 || buf_[i - 1] != '\r'))
          return fail(400, "bare LF in the request head (lines end in CRLF)");
      return Result::kNeedMore;
    }
    head_end_ = end + 4;
    if (parseHead(std::string_view(buf_).substr(0, end + 2)) == Result::kError) return result_;
  } else if (buf_.size() < head_end_ + body_len_) {
    buf_.append(bytes.substr(0, std::min(bytes.size(), head_end_ + body_len_ - buf_.size())));
  }
  if (buf_.size() >= head_end_ + body_len_) {
    req_.body = buf_.substr(head_end_, body_len_);
    return result_ = Result::kDone;
  }
  return Result::kNeedMore;
}

HttpRequestParser::Result HttpRequestParser::parseHead(std::string_view head) {
  // head: lines each ending in CRLF.
  size_t eol = head.find("\r\n");
  std::string_view line = head.substr(0, eol);
  for (char c : head)
    if (c == '\0') return fail(400, "NUL byte in the request head");
  size_t sp1 = line.find(' ');
  size_t sp2 = sp1 == std::string_view::npos ? sp1 : line.find(' ', sp1 + 1);
  if (sp1 == std::string_view::npos || sp2 == std::string_view::npos ||
      line.find(' ', sp2 + 1) != std::string_view::npos)
    return fail(400, "request line is not METHOD TARGET VERSION");
  req_.method = std::string(line.substr(0, sp1));
  req_.target = std::string(line.substr(sp1 + 1, sp2 - sp1 - 1));
  req_.version = std::string(line.substr(sp2 + 1));
  if (req_.method.empty() || req_.method.size() > 16 ||
      !std::all_of(req_.method.begin(), req_.method.end(),
                   [](char c) { return c >= 'A' && c <= 'Z'; }))
    return fail(400, "method is not an upper-case token");
  if (req_.version.rfind("HTTP/", 0) != 0) return fail(400, "version is not HTTP/x.y");
  if (req_.version != "HTTP/1.1" && req_.version != "HTTP/1.0")
    return fail(505, "HTTP version " + req_.version + " (this server speaks HTTP/1.0 and 1.1)");
  if (req_.target.empty() || req_.target[0] != '/')
    return fail(400, "request target does not start with '/'");
  for (char c : req_.target)
    if (static_cast<unsigned char>(c) <= 0x20 || static_cast<unsigned char>(c) >= 0x7f)
      return fail(400, "control or non-ASCII byte in the request target");
  size_t q = req_.target.find('?');
  std::string_view raw_path = std::string_view(req_.target).substr(0, q);
  if (!percentDecode(raw_path, false, &req_.path))
    return fail(400, "bad percent-escape in the path");
  if (q != std::string::npos) {
    std::string_view qs = std::string_view(req_.target).substr(q + 1);
    while (!qs.empty()) {
      size_t amp = qs.find('&');
      std::string_view part = qs.substr(0, amp);
      qs = amp == std::string_view::npos ? std::string_view{} : qs.substr(amp + 1);
      if (part.empty()) continue;
      size_t eq = part.find('=');
      std::string k, v;
      if (!percentDecode(part.substr(0, eq), true, &k) ||
          (eq != std::string_view::npos && !percentDecode(part.substr(eq + 1), true, &v)))
        return fail(400, "bad percent-escape in the query");
      req_.query.emplace_back(std::move(k), std::move(v));
    }
  }
  size_t count = 0;
  for (size_t at = eol + 2; at < head.size();) {
    size_t e = head.find("\r\n", at);
    std::string_view h = head.substr(at, e - at);
    at = e + 2;
    if (++count > limits_.max_headers)
      return fail(431, "more than " + std::to_string(limits_.max_headers) + " header lines");
    if (!h.empty() && (h[0] == ' ' || h[0] == '\t'))
      return fail(400, "folded header line (obsolete line folding is not accepted)");
    size_t colon = h.find(':');
    if (colon == std::string_view::npos || colon == 0)
      return fail(400, "header line without a name and ':'");
    std::string name(h.substr(0, colon));
    if (!std::all_of(name.begin(), name.end(), isTokenChar))
      return fail(400, "header name '" + name.substr(0, 40) + "' is not a token");
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    std::string value(trim(h.substr(colon + 1)));
    for (char c : value)
      if ((static_cast<unsigned char>(c) < 0x20 && c != '\t') || c == 0x7f)
        return fail(400, "control character in header '" + name + "'");
    if (name == "content-length" && req_.headers.count(name))
      return fail(400, "Content-Length given twice");
    auto [it, fresh] = req_.headers.emplace(name, value);
    if (!fresh) it->second += ", " + value;
  }
  if (req_.headers.count("transfer-encoding"))
    return fail(501, "Transfer-Encoding is not supported (send Content-Length)");
  if (auto it = req_.headers.find("content-length"); it != req_.headers.end()) {
    const std::string& v = it->second;
    if (v.empty() || v.size() > 9 ||
        !std::all_of(v.begin(), v.end(), [](char c) { return c >= '0' && c <= '9'; }))
      return fail(400, "Content-Length '" + v.substr(0, 20) + "' is not a number");
    body_len_ = std::stoul(v);
    if (body_len_ > limits_.max_body)
      return fail(413, "body of " + v + " bytes (max " + std::to_string(limits_.max_body) + ")");
  }
  if (req_.version == "HTTP/1.1" && !req_.headers.count("host"))
    return fail(400, "HTTP/1.1 request without Host");
  return Result::kNeedMore;
}

const char* reasonPhrase(int status) {
  switch (status) {
    case 200:
      return "OK";
    case 204:
      return "No Content";
    case 400:
      return "Bad Request";
    case 401:
      return "Unauthorized";
    case 403:
      return "Forbidden";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 408:
      return "Request Timeout";
    case 409:
      return "Conflict";
    case 413:
      return "Content Too Large";
    case 414:
      return "URI Too Long";
    case 431:
      return "Request Header Fields Too Large";
    case 500:
      return "Internal Server Error";
    case 501:
      return "Not Implemented";
    case 503:
      return "Service Unavailable";
    case 505:
      return "HTTP Version Not Supported";
  }
  return "Unknown";
}

}  // namespace glcave::console
