// Option parsing, input expansion, files and progress for the `giv` command.
#include "cli.hpp"

#include <glob.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "natural_order.hpp"

namespace giv::cli {

namespace fs = std::filesystem;

const char* const kExitHelp =
    "Exit status:\n"
    "  0  success\n"
    "  1  check failed: verify or compare found the file or the meshes wrong\n"
    "  2  usage: unknown command or option, missing or bad option value\n"
    "  3  file: missing, unreadable or unwritable file or directory\n"
    "  4  mesh: an input mesh the encoder cannot take (unsupported format, broken, several\n"
    "     pieces without --largest-component, absurd coordinates)\n"
    "  5  stream: a .giv file that is corrupt, truncated or of an unsupported version\n"
    "  6  codec: the H.264 encoder or decoder failed\n"
    "  7  internal error (a bug: please report it)\n";

void fail(int exit_code, const std::string& message) {
  throw Failure{exit_code, message};
}

int exit_for(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return kExitOk;
    case StatusCode::kInvalidArgument:
      return kExitUsage;
    case StatusCode::kIoError:
      return kExitIo;
    case StatusCode::kBadMesh:
    case StatusCode::kUnsupported:
      return kExitBadMesh;
    case StatusCode::kCodecError:
      return kExitCodec;
    case StatusCode::kInternal:
      return kExitInternal;
  }
  return kExitInternal;
}

void check(const Status& status) {
  if (!status.is_ok()) fail(exit_for(status.code()), status.message());
}

// ---- Args ---------------------------------------------------------------------------------------

Args::Args(std::string command, std::vector<OptionSpec> specs, const char* help, int argc,
           char** argv)
    : command_(std::move(command)) {
  auto find = [&](const std::string& name) -> const OptionSpec* {
    for (const OptionSpec& s : specs)
      if (name == s.name || (s.alias && name == s.alias)) return &s;
    return nullptr;
  };
  bool only_positional = false;
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (only_positional || a.size() < 2 || a[0] != '-' ||
        (std::isdigit(static_cast<unsigned char>(a[1])) && a[1] != '-')) {
      positional_.push_back(a);
      continue;
    }
    if (a == "--") {
      only_positional = true;
      continue;
    }
    if (a == "--help" || a == "-h") {
      std::fputs(help, stdout);
      throw HelpShown{};
    }
    std::string value;
    bool inline_value = false;
    const size_t eq = a.find('=');
    if (a.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = a.substr(eq + 1);
      a = a.substr(0, eq);
      inline_value = true;
    }
    const OptionSpec* spec = find(a);
    if (!spec) usage_error("unknown option '" + a + "'");
    if (spec->value_name == nullptr) {
      if (inline_value) usage_error("option '" + a + "' takes no value");
      values_[spec->name] = "";
      continue;
    }
    if (!inline_value) {
      if (i + 1 >= argc) usage_error("option '" + a + "' needs a value (" + spec->value_name + ")");
      value = argv[++i];
    }
    values_[spec->name] = value;
  }
}

void Args::usage_error(const std::string& message) const {
  fail(kExitUsage, message + " (see 'giv " + command_ + " --help')");
}

std::string Args::str(const std::string& name, const std::string& fallback) const {
  auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

long long parse_integer(const std::string& text, long long lo, long long hi,
                        const std::string& what) {
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE || v < lo || v > hi)
    fail(kExitUsage, what + ": '" + text + "' is not an integer in " + std::to_string(lo) + ".." +
                         std::to_string(hi));
  return v;
}

long long Args::integer(const std::string& name, long long lo, long long hi,
                        long long fallback) const {
  if (!has(name)) return fallback;
  try {
    return parse_integer(str(name), lo, hi, name);
  } catch (const Failure& f) {
    usage_error(f.message);
  }
}

double parse_number(const std::string& text, double lo, double hi, const std::string& what) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi) {
    char range[96];
    std::snprintf(range, sizeof range, "%g..%g", lo, hi);
    fail(kExitUsage, what + ": '" + text + "' is not a number in " + range);
  }
  return v;
}

double Args::number(const std::string& name, double lo, double hi, double fallback) const {
  if (!has(name)) return fallback;
  try {
    return parse_number(str(name), lo, hi, name);
  } catch (const Failure& f) {
    usage_error(f.message);
  }
}

std::vector<std::string> Args::list(const std::string& name) const {
  std::vector<std::string> out;
  const std::string s = str(name);
  size_t start = 0;
  while (start <= s.size()) {
    const size_t comma = s.find(',', start);
    out.push_back(s.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

void Args::expect_positional(size_t lo, size_t hi, const char* what) const {
  if (positional_.size() < lo) usage_error(std::string("missing ") + what);
  if (positional_.size() > hi) usage_error("unexpected argument '" + positional_[hi] + "'");
}

// ---- Files --------------------------------------------------------------------------------------

bool is_mesh_path(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".ply" || ext == ".obj" || ext == ".off" || ext == ".stl";
}

std::vector<std::string> expand_inputs(const std::vector<std::string>& args) {
  std::vector<std::string> out;
  for (const std::string& arg : args) {
    std::error_code ec;
    const fs::file_status st = fs::status(arg, ec);
    if (fs::is_directory(st)) {
      std::vector<std::string> found;
      for (const auto& entry : fs::directory_iterator(arg, ec))
        if (entry.is_regular_file() && is_mesh_path(entry.path().string()))
          found.push_back(entry.path().string());
      if (ec) fail(kExitIo, "cannot read directory '" + arg + "': " + ec.message());
      if (found.empty())
        fail(kExitIo, "directory '" + arg + "' holds no mesh file (.ply .obj .off .stl)");
      std::sort(found.begin(), found.end(), metrics::natural_less);
      out.insert(out.end(), found.begin(), found.end());
    } else if (fs::exists(st)) {
      out.push_back(arg);
    } else if (arg.find_first_of("*?[") != std::string::npos) {
      glob_t g;
      std::vector<std::string> found;
      if (::glob(arg.c_str(), 0, nullptr, &g) == 0) {
        for (size_t k = 0; k < g.gl_pathc; ++k)
          if (!fs::is_directory(g.gl_pathv[k])) found.push_back(g.gl_pathv[k]);
      }
      globfree(&g);
      if (found.empty()) fail(kExitIo, "no file matches '" + arg + "'");
      std::sort(found.begin(), found.end(), metrics::natural_less);
      out.insert(out.end(), found.begin(), found.end());
    } else {
      fail(kExitIo, "cannot open '" + arg + "': no such file or directory");
    }
  }
  return out;
}

void make_directory(const std::string& path) {
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec || !fs::is_directory(path))
    fail(kExitIo, "cannot create directory '" + path +
                      "': " + (ec ? ec.message() : std::string("a file of that name exists")));
}

std::vector<uint8_t> read_file(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) fail(kExitIo, "cannot read '" + path + "': it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(kExitIo, "cannot open '" + path + "': " + std::strerror(errno));
  std::vector<uint8_t> data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) fail(kExitIo, "cannot read '" + path + "'");
  return data;
}

uint64_t file_size(const std::string& path) {
  std::error_code ec;
  const auto n = fs::file_size(path, ec);
  return ec ? 0 : uint64_t(n);
}

std::string human_bytes(uint64_t bytes) {
  char buf[32];
  if (bytes < 10000)
    std::snprintf(buf, sizeof buf, "%llu B", static_cast<unsigned long long>(bytes));
  else if (bytes < 10000000)
    std::snprintf(buf, sizeof buf, "%.1f KB", bytes / 1e3);
  else
    std::snprintf(buf, sizeof buf, "%.1f MB", bytes / 1e6);
  return buf;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += char(c);
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += char(c);
    }
  }
  return out + "\"";
}

// ---- Progress -----------------------------------------------------------------------------------

Progress::Progress(std::string what, long total)
    : what_(std::move(what)),
      total_(total),
      tty_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()) {}

double Progress::seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::update(long done, const std::string& detail) {
  const double t = seconds();
  const double rate = t > 0 ? done / t : 0;
  char eta[32] = "";
  if (total_ > 0 && rate > 0) {
    const long s = std::lround((total_ - done) / rate);
    std::snprintf(eta, sizeof eta, "ETA %ld:%02ld", s / 60, s % 60);
  }
  char line[256];
  if (tty_) {
    std::string bar;
    if (total_ > 0) {
      const int width = 28, fill = int(width * double(done) / double(total_));
      bar = "[" + std::string(std::min(fill, width), '#') +
            std::string(width - std::min(fill, width), '.') + "] ";
    }
    std::snprintf(line, sizeof line, "\r%s %s%ld/%ld  %.1f frames/s  %s  %s\033[K", what_.c_str(),
                  bar.c_str(), done, total_, rate, eta, detail.c_str());
    std::fputs(line, stderr);
    drawn_ = true;
  } else {
    const long tenth = total_ > 0 ? done * 10 / total_ : 0;
    if (total_ > 20 && tenth == last_tenth_ && t - last_line_ < 5 && done != total_) return;
    last_tenth_ = tenth;
    last_line_ = t;
    std::snprintf(line, sizeof line, "%s %ld/%ld  %.1f frames/s  %s  %s\n", what_.c_str(), done,
                  total_, rate, eta, detail.c_str());
    std::fputs(line, stderr);
  }
  std::fflush(stderr);
}

void Progress::finish() {
  if (tty_ && drawn_) std::fputs("\n", stderr);
  drawn_ = false;
}

}  // namespace giv::cli
