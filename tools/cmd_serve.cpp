// giv serve: a static HTTP/1.1 server on 127.0.0.1 that answers range requests, so a browser can
// stream a .giv (the web player fetches the header, the index at the end, then segments by byte
// range) and the player itself (examples/web, built into the build tree) from one origin.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "cli.hpp"
#include "commands.hpp"

#ifndef GIV_WEB_PLAYER_DIR
#define GIV_WEB_PLAYER_DIR ""
#endif

namespace giv::cli {

namespace {
const char kHelp[] =
    "Usage: giv serve DIR [--port N] [--player DIR]\n"
    "\n"
    "Serves the files of DIR over HTTP on 127.0.0.1 (never on other interfaces), answering range\n"
    "requests (206 Partial Content), and the web player under /player/. Open the printed address\n"
    "in a browser with WebCodecs (Chromium): http://127.0.0.1:PORT/player/?src=/NAME.giv\n"
    "Stops on Ctrl-C. Paths containing '..' are refused.\n"
    "\n"
    "Options:\n"
    "  --port N      TCP port (default 8000; 0 picks a free one, printed on the first line)\n"
    "  --player DIR  the web player's files (default: the build tree's examples/web)\n"
    "  -h, --help    this help\n";

const char* mime_type(const std::string& path) {
  const auto dot = path.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  if (ext == "html") return "text/html; charset=utf-8";
  if (ext == "js" || ext == "mjs") return "text/javascript; charset=utf-8";
  if (ext == "wasm") return "application/wasm";
  if (ext == "json") return "application/json";
  if (ext == "css") return "text/css";
  if (ext == "png") return "image/png";
  return "application/octet-stream";
}

bool send_all(int fd, const char* data, size_t n) {
  while (n > 0) {
    const ssize_t k = ::send(fd, data, n, MSG_NOSIGNAL);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    data += k;
    n -= size_t(k);
  }
  return true;
}

bool send_status(int fd, int code, const char* reason, const std::string& extra = "") {
  const std::string body = std::to_string(code) + " " + reason + "\n";
  const std::string head =
      "HTTP/1.1 " + std::to_string(code) + " " + reason +
      "\r\nContent-Type: text/plain\r\nContent-Length: " + std::to_string(body.size()) + "\r\n" +
      extra + "\r\n";
  return send_all(fd, head.data(), head.size()) && send_all(fd, body.data(), body.size());
}

std::string percent_decode(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(uint8_t(s[i + 1])) &&
        std::isxdigit(uint8_t(s[i + 2]))) {
      out += char(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

struct Roots {
  std::string data, player;
};

// Maps a URL path to a file: /player/X -> player/X (/player/ -> index.html), else data/X.
bool resolve(const Roots& roots, std::string url, std::string* file) {
  const auto q = url.find_first_of("?#");
  if (q != std::string::npos) url.resize(q);
  url = percent_decode(url);
  if (url.empty() || url[0] != '/' || url.find("..") != std::string::npos ||
      url.find('\0') != std::string::npos)
    return false;
  if (url == "/player" || url.rfind("/player/", 0) == 0) {
    std::string rest = url.size() > 8 ? url.substr(8) : "";
    if (rest.empty()) rest = "index.html";
    *file = roots.player + "/" + rest;
  } else {
    *file = roots.data + url;
  }
  struct stat st {};
  if (::stat(file->c_str(), &st) != 0) return false;
  if (S_ISDIR(st.st_mode)) {
    *file += "/index.html";
    if (::stat(file->c_str(), &st) != 0) return false;
  }
  return S_ISREG(st.st_mode);
}

// Parses "bytes=A-B", "bytes=A-", "bytes=-N" against size; false when unsatisfiable.
bool parse_range(const std::string& value, uint64_t size, uint64_t* first, uint64_t* last) {
  if (value.rfind("bytes=", 0) != 0 || value.find(',') != std::string::npos || size == 0)
    return false;
  const std::string spec = value.substr(6);
  const auto dash = spec.find('-');
  if (dash == std::string::npos) return false;
  const std::string a = spec.substr(0, dash), b = spec.substr(dash + 1);
  auto digits = [](const std::string& s) {
    return !s.empty() && s.size() < 19 && s.find_first_not_of("0123456789") == std::string::npos;
  };
  if (a.empty()) {
    if (!digits(b)) return false;
    const uint64_t n = std::stoull(b);
    if (n == 0) return false;
    *first = n >= size ? 0 : size - n;
    *last = size - 1;
    return true;
  }
  if (!digits(a) || (!b.empty() && !digits(b))) return false;
  *first = std::stoull(a);
  *last = b.empty() ? size - 1 : std::min<uint64_t>(std::stoull(b), size - 1);
  return *first < size && *first <= *last;
}

// Serves one connection (keep-alive) until the client closes, an error, or 10 s of silence.
void serve_connection(int fd, Roots roots) {
  timeval tv{10, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  std::string buf;
  char tmp[8192];
  for (;;) {
    size_t end;
    while ((end = buf.find("\r\n\r\n")) == std::string::npos) {
      if (buf.size() > 65536) return (void)::close(fd);
      const ssize_t k = ::recv(fd, tmp, sizeof tmp, 0);
      if (k <= 0) return (void)::close(fd);
      buf.append(tmp, size_t(k));
    }
    const std::string head = buf.substr(0, end);
    buf.erase(0, end + 4);
    const auto eol = head.find("\r\n");
    const std::string request_line = head.substr(0, eol);
    std::string method, url, range;
    bool close_after = false;
    {
      const auto s1 = request_line.find(' ');
      const auto s2 = request_line.find(' ', s1 == std::string::npos ? 0 : s1 + 1);
      if (s1 == std::string::npos || s2 == std::string::npos) {
        send_status(fd, 400, "Bad Request", "Connection: close\r\n");
        return (void)::close(fd);
      }
      method = request_line.substr(0, s1);
      url = request_line.substr(s1 + 1, s2 - s1 - 1);
      close_after = request_line.substr(s2 + 1) == "HTTP/1.0";
    }
    size_t pos = eol == std::string::npos ? head.size() : eol + 2;
    while (pos < head.size()) {
      auto next = head.find("\r\n", pos);
      if (next == std::string::npos) next = head.size();
      const std::string line = head.substr(pos, next - pos);
      pos = next + 2;
      const auto colon = line.find(':');
      if (colon == std::string::npos) continue;
      std::string name = line.substr(0, colon);
      for (auto& c : name) c = char(std::tolower(uint8_t(c)));
      std::string value = line.substr(colon + 1);
      while (!value.empty() && value[0] == ' ') value.erase(0, 1);
      if (name == "range") range = value;
      if (name == "connection" && (value == "close" || value == "Close")) close_after = true;
      if (name == "content-length" && value != "0") close_after = true;  // no request bodies
    }
    const char* conn = close_after ? "Connection: close\r\n" : "";
    std::string file;
    bool ok = true;
    if (method != "GET" && method != "HEAD") {
      ok = send_status(fd, 405, "Method Not Allowed", std::string("Allow: GET, HEAD\r\n") + conn);
    } else if (!resolve(roots, url, &file)) {
      ok = send_status(fd, 404, "Not Found", conn);
    } else {
      std::ifstream in(file, std::ios::binary);
      struct stat st {};
      if (!in || ::stat(file.c_str(), &st) != 0) {
        ok = send_status(fd, 403, "Forbidden", conn);
      } else {
        const uint64_t size = uint64_t(st.st_size);
        uint64_t first = 0, last = size ? size - 1 : 0;
        int code = 200;
        if (!range.empty()) {
          if (parse_range(range, size, &first, &last)) {
            code = 206;
          } else {
            ok = send_status(fd, 416, "Range Not Satisfiable",
                             "Content-Range: bytes */" + std::to_string(size) + "\r\n" + conn);
            code = 0;
          }
        }
        if (code) {
          const uint64_t length = size ? last - first + 1 : 0;
          std::string h =
              "HTTP/1.1 " + std::string(code == 206 ? "206 Partial Content" : "200 OK") +
              "\r\nContent-Type: " + mime_type(file) +
              "\r\nAccept-Ranges: bytes\r\nCache-Control: no-cache\r\nContent-Length: " +
              std::to_string(length) + "\r\n";
          if (code == 206)
            h += "Content-Range: bytes " + std::to_string(first) + "-" + std::to_string(last) +
                 "/" + std::to_string(size) + "\r\n";
          h += conn;
          h += "\r\n";
          ok = send_all(fd, h.data(), h.size());
          if (ok && method == "GET" && length > 0) {
            in.seekg(std::streamoff(first));
            std::vector<char> chunk(1 << 16);
            uint64_t left = length;
            while (ok && left > 0) {
              const size_t n = size_t(std::min<uint64_t>(left, chunk.size()));
              if (!in.read(chunk.data(), std::streamsize(n))) ok = false;
              ok = ok && send_all(fd, chunk.data(), n);
              left -= n;
            }
          }
        }
      }
    }
    if (!ok || close_after) return (void)::close(fd);
  }
}

}  // namespace

int cmd_serve(int argc, char** argv) {
  Args args("serve", {{"--port", "N"}, {"--player", "DIR"}}, kHelp, argc, argv);
  args.expect_positional(1, 1, "one directory to serve");
  Roots roots;
  roots.data = args.positional()[0];
  roots.player = args.str("--player", GIV_WEB_PLAYER_DIR);
  const int port = int(args.integer("--port", 0, 65535, 8000));
  struct stat st {};
  if (::stat(roots.data.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    fail(kExitIo, roots.data + ": not a directory");
  if (roots.player.empty() || ::stat((roots.player + "/index.html").c_str(), &st) != 0)
    std::fprintf(stderr, "giv serve: warning: no web player at '%s' (--player DIR)\n",
                 roots.player.c_str());

  const int srv = ::socket(AF_INET, SOCK_STREAM, 0);
  if (srv < 0) fail(kExitIo, std::string("socket: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(srv, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(uint16_t(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(srv, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(srv, 64) != 0)
    fail(kExitIo, "127.0.0.1:" + std::to_string(port) + ": " + std::strerror(errno));
  socklen_t len = sizeof addr;
  ::getsockname(srv, reinterpret_cast<sockaddr*>(&addr), &len);
  ::signal(SIGPIPE, SIG_IGN);
  std::printf(
      "serving %s on http://127.0.0.1:%u/ (player: http://127.0.0.1:%u/player/?src=/NAME.giv)\n",
      roots.data.c_str(), unsigned(ntohs(addr.sin_port)), unsigned(ntohs(addr.sin_port)));
  std::fflush(stdout);
  for (;;) {
    const int fd = ::accept(srv, nullptr, nullptr);
    if (fd < 0) {
      if (errno == EINTR || errno == ECONNABORTED) continue;
      fail(kExitIo, std::string("accept: ") + std::strerror(errno));
    }
    std::thread(serve_connection, fd, roots).detach();
  }
}

}  // namespace giv::cli
