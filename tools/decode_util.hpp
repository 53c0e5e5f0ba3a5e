// The decoding side of the tools: a .giv file through libdec + the libavcodec adapter, one tier
// at a time, as enc::TriMesh frames. Failures become cli::Failure with the documented statuses.
#ifndef GIV_TOOLS_DECODE_UTIL_HPP
#define GIV_TOOLS_DECODE_UTIL_HPP

#include <cstdint>
#include <string>
#include <vector>

#include "cli.hpp"
#include "giv/giv_dec.h"
#include "giv/mesh.hpp"
#include "giv_dec_avcodec.h"

namespace giv::cli {

class DecodedFile {
 public:
  explicit DecodedFile(const std::string& path);  // reads the file, parses its sequence header
  ~DecodedFile();
  DecodedFile(const DecodedFile&) = delete;
  DecodedFile& operator=(const DecodedFile&) = delete;

  const giv_sequence_info& info() const { return info_; }
  void open_tier(uint32_t tier);  // restarts decoding from frame 0 in that tier
  // Next frame in presentation order; false after the last.
  bool next(enc::TriMesh* mesh, uint32_t* frame);
  const std::vector<uint8_t>& bytes() const { return data_; }

 private:
  [[noreturn]] void fail_status(giv_status st, const std::string& what) const;
  std::string path_;
  std::vector<uint8_t> data_;
  giv_sequence_info info_{};
  giv_avc_file* file_ = nullptr;
  uint32_t tier_ = 0;
};

// Exit status for a libdec/adapter status.
int exit_for_dec(giv_status st);
// --tier value: a grid size present in the file, or a tier index; default 0.
uint32_t pick_tier(const giv_sequence_info& info, const Args& args, const char* option);

}  // namespace giv::cli

#endif  // GIV_TOOLS_DECODE_UTIL_HPP
