// An output file that never destroys what was there: a regular (or new) path is written to a
// temporary file beside it and renamed over it only on commit(); a failure, an exception or
// SIGINT/SIGTERM/SIGHUP removes only that temporary file. A path that exists and is not a regular
// file (a pipe, a device such as /dev/null or /dev/stdout) is written as a stream, in place, and
// never removed.
#ifndef GIV_TOOLS_OUTPUT_FILE_HPP
#define GIV_TOOLS_OUTPUT_FILE_HPP

#include <cstdio>
#include <string>
#include <vector>

namespace giv::cli {

class OutputFile {
 public:
  // Fails (kExitUsage) when path names one of `inputs` (the same file, however spelled), and
  // (kExitIo) when it cannot be created.
  OutputFile(const std::string& path, const std::vector<std::string>& inputs);
  ~OutputFile();  // not committed: removes the temporary file
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  // kExitUsage when path names one of inputs (the same file, however spelled).
  static void refuse_input(const std::string& path, const std::vector<std::string>& inputs);

  FILE* file() const { return file_; }
  bool streaming() const { return streaming_; }  // a pipe or device: no rename, no removal
  // Flushes, closes and renames the temporary file over the path. kExitIo on failure.
  void commit();

 private:
  void discard();
  std::string path_, target_, temp_;
  FILE* file_ = nullptr;
  bool streaming_ = false;
};

}  // namespace giv::cli

#endif  // GIV_TOOLS_OUTPUT_FILE_HPP
