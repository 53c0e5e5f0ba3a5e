#include "output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "cli.hpp"

namespace giv::cli {

namespace {

namespace fs = std::filesystem;

// The temporary file a signal handler must remove (one output at a time per process).
char g_temp[4096];
std::atomic<bool> g_armed{false};

extern "C" void on_signal(int sig) {
  if (g_armed.load()) ::unlink(g_temp);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void arm(const std::string& temp) {
  std::snprintf(g_temp, sizeof g_temp, "%s", temp.c_str());
  g_armed.store(true);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(sig, &sa, nullptr);
  }
}

void disarm() {
  g_armed.store(false);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, SIG_DFL);
}

}  // namespace

void OutputFile::refuse_input(const std::string& path, const std::vector<std::string>& inputs) {
  std::error_code ec;
  for (const std::string& in : inputs)
    if (fs::equivalent(path, in, ec))
      fail(kExitUsage, "the output '" + path + "' is also an input ('" + in + "')");
}

OutputFile::OutputFile(const std::string& path, const std::vector<std::string>& inputs)
    : path_(path) {
  refuse_input(path, inputs);
  struct stat st;
  const bool exists = ::stat(path.c_str(), &st) == 0;
  if (exists && S_ISDIR(st.st_mode)) fail(kExitIo, "cannot write '" + path + "': a directory");
  if (exists && !S_ISREG(st.st_mode)) {  // pipe, device, socket: a stream, never removed
    file_ = std::fopen(path.c_str(), "wb");
    if (!file_) fail(kExitIo, "cannot open '" + path + "': " + std::strerror(errno));
    streaming_ = true;
    return;
  }
  // Beside the final file (a symbolic link's target), so that rename stays in one file system.
  target_ = path;
  if (exists) {
    std::error_code ec;
    const fs::path real = fs::canonical(path, ec);
    if (!ec) target_ = real.string();
  }
  const fs::path dir = fs::path(target_).parent_path();
  const std::string base = fs::path(target_).filename().string();
  std::string tmpl = (dir.empty() ? std::string() : dir.string() + "/") + "." + base + ".XXXXXX";
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  const int fd = ::mkstemp(buf.data());
  if (fd < 0) fail(kExitIo, "cannot create '" + path + "': " + std::strerror(errno));
  temp_ = buf.data();
  arm(temp_);
  // The permissions an ordinary create would give (or the existing file's).
  mode_t mode;
  if (exists) {
    mode = st.st_mode & 07777;
  } else {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    mode = 0666 & ~mask;
  }
  if (::fchmod(fd, mode) != 0) {
    // Not fatal: the file stays private to its owner.
  }
  file_ = ::fdopen(fd, "w+b");
  if (!file_) {
    ::close(fd);
    discard();
    fail(kExitIo, "cannot create '" + path + "': " + std::strerror(errno));
  }
}

OutputFile::~OutputFile() {
  discard();
}

void OutputFile::discard() {
  if (file_) std::fclose(file_);
  file_ = nullptr;
  if (!temp_.empty()) {
    ::unlink(temp_.c_str());
    temp_.clear();
    disarm();
  }
}

void OutputFile::commit() {
  if (!file_) fail(kExitIo, "cannot write '" + path_ + "'");
  bool ok = std::fflush(file_) == 0 && !std::ferror(file_);
  if (!streaming_) ok = ok && ::fsync(fileno(file_)) == 0;
  ok = std::fclose(file_) == 0 && ok;
  file_ = nullptr;
  if (!ok) {
    discard();
    fail(kExitIo, "cannot write '" + path_ + "': " + std::strerror(errno));
  }
  if (streaming_) return;
  if (::rename(temp_.c_str(), target_.c_str()) != 0) {
    const int err = errno;
    discard();
    fail(kExitIo, "cannot write '" + path_ + "': " + std::strerror(err));
  }
  temp_.clear();
  disarm();
}

}  // namespace giv::cli
