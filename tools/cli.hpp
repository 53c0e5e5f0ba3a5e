// Shared plumbing of the `giv` command: exit statuses, failures, option parsing, input lists,
// progress display. Failures are C++ exceptions inside the tool only; main() turns them into one
// message on stderr and the documented exit status.
#ifndef GIV_TOOLS_CLI_HPP
#define GIV_TOOLS_CLI_HPP

#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "giv/status.hpp"

namespace giv::cli {

// Exit statuses, one per class of failure (documented in `giv --help` and README.md).
enum Exit : int {
  kExitOk = 0,
  kExitCheckFailed = 1,  // verify/compare ran and found the file or meshes wrong
  kExitUsage = 2,        // unknown command or option, missing or bad option value
  kExitIo = 3,           // missing, unreadable or unwritable file or directory
  kExitBadMesh = 4,      // an input mesh the encoder cannot take (unsupported, broken)
  kExitBadStream = 5,    // a .giv file that is corrupt, truncated or of an unsupported version
  kExitCodec = 6,        // the H.264 encoder or decoder failed
  kExitInternal = 7,     // a bug: please report
};

// Help text for the exit statuses (shared by `giv --help` and the subcommands).
extern const char* const kExitHelp;

struct Failure {
  int exit_code;
  std::string message;
};
struct HelpShown {};  // --help was printed: exit 0

[[noreturn]] void fail(int exit_code, const std::string& message);
// Exit status for an encoder Status.
int exit_for(StatusCode code);
// Throws a Failure for a non-ok Status (message kept: the libraries name the thing).
void check(const Status& status);

struct OptionSpec {
  const char* name;             // "--qp" (long) ; short aliases via `alias`
  const char* value_name;       // nullptr: a flag without value
  const char* alias = nullptr;  // "-o"
};

// Parsed command line of one subcommand. Accessors validate values and fail with kExitUsage,
// naming the option and the accepted range.
class Args {
 public:
  Args(std::string command, std::vector<OptionSpec> specs, const char* help, int argc, char** argv);

  bool flag(const std::string& name) const { return values_.count(name) != 0; }
  bool has(const std::string& name) const { return values_.count(name) != 0; }
  std::string str(const std::string& name, const std::string& fallback = "") const;
  long long integer(const std::string& name, long long lo, long long hi, long long fallback) const;
  double number(const std::string& name, double lo, double hi, double fallback) const;
  std::vector<std::string> list(const std::string& name) const;  // comma separated
  const std::vector<std::string>& positional() const { return positional_; }
  // Fails unless the number of positional arguments is in [lo, hi].
  void expect_positional(size_t lo, size_t hi, const char* what) const;
  [[noreturn]] void usage_error(const std::string& message) const;
  const std::string& command() const { return command_; }

 private:
  std::string command_;
  std::map<std::string, std::string> values_;
  std::vector<std::string> positional_;
};

long long parse_integer(const std::string& text, long long lo, long long hi,
                        const std::string& what);
double parse_number(const std::string& text, double lo, double hi, const std::string& what);

// Expands INPUT arguments: a file is taken as is, a directory gives its mesh files, a pattern with
// * ? [ gives its matches. Each directory/pattern is sorted in natural order (frame2 before
// frame10); explicit files keep the order given. Fails with kExitIo naming the argument when it
// does not exist or yields no mesh file.
std::vector<std::string> expand_inputs(const std::vector<std::string>& args);
bool is_mesh_path(const std::string& path);
// Creates the directory (and parents); kExitIo on failure.
void make_directory(const std::string& path);
std::vector<uint8_t> read_file(const std::string& path);
uint64_t file_size(const std::string& path);

// Progress on stderr: a redrawn bar with rate and ETA on a terminal; otherwise plain lines (every
// update for short runs, else each tenth of the total or every 5 s).
class Progress {
 public:
  Progress(std::string what, long total);  // total < 0: unknown
  void update(long done, const std::string& detail = "");
  void finish();
  double seconds() const;

 private:
  std::string what_;
  long total_;
  bool tty_;
  bool drawn_ = false;
  long last_tenth_ = -1;     // plain mode: last tenth of the total reported
  double last_line_ = -1e9;  // plain mode: time of the last line
  std::chrono::steady_clock::time_point start_;
};

std::string human_bytes(uint64_t bytes);
// JSON string literal (with quotes) for s.
std::string json_string(const std::string& s);

}  // namespace giv::cli

#endif  // GIV_TOOLS_CLI_HPP
