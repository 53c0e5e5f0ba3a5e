// Replay driver: links in place of libFuzzer so every fuzz target also builds with gcc as a plain
// program that runs LLVMFuzzerTestOneInput once per file (arguments: files or directories,
// searched recursively, in sorted order). Each input is copied into a buffer of exactly its size so
// that a sanitizer build catches reads past the end. Fails when no input was found.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);
extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) __attribute__((weak));

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  if (LLVMFuzzerInitialize) LLVMFuzzerInitialize(&argc, &argv);
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    std::error_code ec;
    if (argv[i][0] == '-') continue;  // libFuzzer-style flags are ignored
    if (fs::is_directory(argv[i], ec)) {
      for (const auto& e : fs::recursive_directory_iterator(argv[i], ec))
        if (e.is_regular_file(ec)) files.push_back(e.path().string());
    } else if (fs::is_regular_file(argv[i], ec)) {
      files.push_back(argv[i]);
    } else {
      std::fprintf(stderr, "replay: %s: not a file or directory\n", argv[i]);
      return 2;
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    std::fprintf(stderr, "replay: no input files\n");
    return 2;
  }
  for (const std::string& f : files) {
    std::ifstream in(f, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in.good() && !in.eof()) {
      std::fprintf(stderr, "replay: cannot read %s\n", f.c_str());
      return 2;
    }
    std::fprintf(stderr, "replay: %s (%zu bytes)\n", f.c_str(), bytes.size());
    uint8_t* exact = static_cast<uint8_t*>(std::malloc(bytes.size() ? bytes.size() : 1));
    if (!exact) return 3;
    if (!bytes.empty()) std::memcpy(exact, bytes.data(), bytes.size());
    LLVMFuzzerTestOneInput(exact, bytes.size());
    std::free(exact);
  }
  std::fprintf(stderr, "replay: %zu inputs OK\n", files.size());
  return 0;
}
