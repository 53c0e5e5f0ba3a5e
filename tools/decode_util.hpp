// The decoding side of the tools, entirely through libdec's public C API and the libavcodec
// adapter: a .giv input read in pieces (a file or a pipe: memory stays bounded), one decoder per
// tier fed the same bytes, and recovery after damage (the decoder resumes at the next segment it
// finds, the loss is reported). Failures become cli::Failure with the documented statuses.
#ifndef GIV_TOOLS_DECODE_UTIL_HPP
#define GIV_TOOLS_DECODE_UTIL_HPP

#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cli.hpp"
#include "giv/giv_dec.h"
#include "giv/mesh.hpp"
#include "giv_dec_avcodec.h"

namespace giv::cli {

// Exit status for a libdec/adapter status met on input bytes.
int exit_for_dec(giv_status st);

// A .giv input: a path, or "-" for standard input. Regular files can be re-read and seeked.
class GivInput {
 public:
  explicit GivInput(const std::string& path);  // kExitIo if it cannot be opened
  ~GivInput();
  GivInput(const GivInput&) = delete;
  GivInput& operator=(const GivInput&) = delete;
  const std::string& path() const { return path_; }
  bool regular() const { return regular_; }
  uint64_t size() const { return size_; }  // regular files only
  size_t read(uint8_t* buf, size_t n);     // 0 at the end; kExitIo on a read error
  void seek(uint64_t offset);              // regular files only
  uint64_t offset() const { return offset_; }
  // The last bytes of a regular file (giv_read_tail) and the INDX they point at, if any.
  bool read_index(std::vector<uint8_t>* indx, uint64_t* index_offset);

 private:
  std::string path_;
  FILE* file_ = nullptr;
  bool owned_ = false, regular_ = false;
  uint64_t size_ = 0, offset_ = 0;
};

// One tier's decode: libdec + (optionally) the H.264 decoder. Bytes are given in file order with
// their offset; meshes and access units go to callbacks. With recovery, a stream error loses the
// frames up to the next segment found (reported in losses()); without, it fails at once.
class TierDecoder {
 public:
  struct Loss {
    std::string what;       // libdec's or the H.264 decoder's message
    uint32_t after_frame;   // frames before this one were unaffected (last good + 1)
    int64_t resumed_frame;  // first frame of the segment decoding resumed at; -1: never
  };
  using MeshFn = std::function<void(uint32_t frame, const giv_avc_mesh& mesh)>;
  using UnitFn = std::function<void(const giv_access_unit& au, giv_decoder* dec)>;

  TierDecoder(std::string name, uint32_t tier, bool pictures, bool recover);
  ~TierDecoder();
  TierDecoder(const TierDecoder&) = delete;
  TierDecoder& operator=(const TierDecoder&) = delete;

  MeshFn on_mesh;
  UnitFn on_unit;
  // Regular files: give the file's first bytes (probe_input), then optionally an index and a
  // seek, then feed from the offset seek returns (or the first segment: seek(0)). Pipes: feed
  // from byte 0 without start(). false: failed (error()).
  bool start(const uint8_t* head, size_t size);
  void load_index(const std::vector<uint8_t>& indx);
  uint64_t seek(uint32_t frame);  // file offset to read from
  // window = the bytes [window_offset, window_offset + size) just read (the newest piece last);
  // piece_offset = where the newest piece begins inside it.
  void feed(const uint8_t* window, size_t size, uint64_t window_offset, uint64_t piece_offset);
  void end();                     // end of input: drains everything
  void stop() { ended_ = true; }  // nothing more wanted: later bytes are ignored
  bool done() const { return failed_ || ended_; }
  const std::vector<Loss>& losses() const { return losses_; }
  const std::vector<std::string>& warnings() const { return warnings_; }
  const giv_sequence_info& info() const { return info_; }
  bool failed() const { return failed_; }
  const std::string& error() const { return error_; }
  giv_status status() const { return status_; }
  giv_decoder* dec() const { return dec_; }
  uint32_t tier() const { return tier_; }

 private:
  bool start_stream();
  void drain_units();
  void drain_pictures(bool flushing);
  void stream_error(giv_status st, const std::string& what);
  void scan(const uint8_t* window, size_t size, uint64_t window_offset);

  std::string name_;
  uint32_t tier_;
  bool pictures_, recover_;
  giv_decoder* dec_ = nullptr;
  giv_avc_decoder* avc_ = nullptr;
  giv_sequence_info info_{};
  std::vector<float> positions_;
  std::vector<uint32_t> indices_;
  uint32_t max_v_ = 0, max_t_ = 0;
  bool scanning_ = false, failed_ = false, ended_ = false;
  uint64_t scan_from_ = 0;
  uint64_t segment_offset_ = 0;  // SEGM offset of the last access unit returned
  int64_t last_frame_ = -1;
  std::vector<Loss> losses_;
  std::vector<std::string> warnings_;
  std::string error_;
  giv_status status_ = GIV_OK;
};

// Reads the whole input once and feeds every decoder the same bytes (pieces of 64 KiB and a
// window of the last two, for the decoders that rescan after damage).
// Reading starts at byte `from` (regular files; 0 for pipes).
void feed_all(GivInput* in, const std::vector<TierDecoder*>& decoders, uint64_t from);

// The sequence header from a regular file's first bytes (*head: those bytes; the input is left
// at its start). A pipe is not probed: tier_count 0.
giv_sequence_info probe_input(GivInput* in, std::vector<uint8_t>* head);

// --tier value: a grid size present in the file, or a tier index; default 0.
uint32_t pick_tier(const giv_sequence_info& info, const Args& args, const char* option);

// enc::TriMesh of an adapter mesh.
void to_trimesh(const giv_avc_mesh& m, enc::TriMesh* mesh);

}  // namespace giv::cli

#endif  // GIV_TOOLS_DECODE_UTIL_HPP
