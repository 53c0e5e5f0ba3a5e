// H.264 4:4:4 encoding of geometry images through libavcodec + libx264.
// X, Y, Z go straight into the Y, Cb, Cr planes (never RGB: ffmpeg would convert it lossily).
// One H264Encoder codes one closed GOP: the first frame is an IDR carrying SPS/PPS and every output
// access unit is Annex B. With b_frames > 0 access units come out in decode order, which then
// differs from presentation order (AccessUnit::frame tells which picture each one codes). The GIV
// encoder creates one instance per segment and tier, so every segment decodes on its own.
#ifndef GIV_ENC_H264_ENCODER_HPP
#define GIV_ENC_H264_ENCODER_HPP

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "giv/status.hpp"

namespace giv::enc {

struct H264Options {
  int width = 0, height = 0;  // of the geometry image, >= 1 each (odd sizes are fine in 4:4:4)
  int bit_depth = 10;         // 10: AV_PIX_FMT_YUV444P10LE, 8: AV_PIX_FMT_YUV444P
  // Luma tiles (picture_layout 1, spec/video.md): an 8-bit 4:2:0 High profile stream whose luma
  // plane holds X, Y, Z side by side in tiles of P = 16 * ceil(width / 16) (width == height),
  // padding repeats each tile's last column and row, chroma is constant 128. Needs bit_depth 8;
  // lossless is refused (transform bypass exists in High 4:4:4 Predictive only).
  bool luma_tiles = false;
  enum class Rate { kQp, kCrf, kBitrate };
  Rate rate = Rate::kQp;
  int qp = 20;           // kQp: 0..51 (0 = lossless)
  double crf = 20;       // kCrf; note crf 0 is NOT lossless at 10 bits
  int bitrate_kbps = 0;  // kBitrate (average bitrate, capped by a VBV of the same rate)
  // kBitrate: the VBV buffer holds this many frames' worth of the rate, at most one second's
  // (0 = one second). encode_gop sets the GOP's length: a segment shorter than the buffer could
  // otherwise spend the initially full buffer on its few frames.
  int vbv_frames = 0;
  bool lossless = false;  // overrides rate: qp 0
  std::string preset = "medium";
  int fps_num = 30, fps_den = 1;
  int threads = 1;  // x264 threads; a fixed count keeps output deterministic
  // Consecutive B-frames x264 may use (0: decode order = presentation order). Geometry images
  // of a 3D video change smoothly, so bi-prediction pays: 3 saved ~7% at equal Hausdorff
  // distance on Samba (qp 30-38).
  int b_frames = 0;
  bool strip_sei = true;  // drop SEI NAL units (x264's option banner): not needed for decoding
  // kQp only (lossy): per-macroblock quantizer offsets from the picture (mb_qp_offsets), so that
  // macroblocks with long 3D steps between samples (limb tips: the Hausdorff maxima) get a finer
  // quantizer. 0 = one quantizer per frame type. The decoder is unaffected (plain H.264). Samba,
  // 128 tier, qp 28-38: BD-rate -21% (bytes at equal mean Hausdorff distance) with strength 5
  // against 0; 3 gave -17%, 7 -15%.
  double mb_offset_strength = 5;
  double mb_offset_max = 10;  // clamp of the offsets, in qp units
};

// One coded picture: an H.264 access unit in Annex B byte-stream format.
struct AccessUnit {
  std::vector<uint8_t> bytes;
  bool idr = false;   // contains an IDR slice (NAL type 5)
  int64_t frame = 0;  // index of the picture within this encoder's input (presentation order)
};

// Geometry image samples: three planes (X, Y, Z) of width*height values in [0, 2^bit_depth),
// row-major, tightly packed.
struct PlanarImage {
  int width = 0, height = 0;
  std::vector<uint16_t> plane[3];
};

class H264Encoder {
 public:
  static StatusOr<std::unique_ptr<H264Encoder>> create(const H264Options& options);
  ~H264Encoder();
  H264Encoder(const H264Encoder&) = delete;
  H264Encoder& operator=(const H264Encoder&) = delete;

  // Queues one picture; appends any access units that became ready to *out.
  // force_idr makes this picture an IDR (the first picture always is one).
  Status encode(const PlanarImage& image, bool force_idr, std::vector<AccessUnit>* out);
  // Drains the encoder (end of GOP/segment); the encoder accepts no more pictures afterwards.
  Status flush(std::vector<AccessUnit>* out);

  // libx264 identification for logs, e.g. "libx264 (x264 core 164)".
  static std::string version();

 private:
  struct Impl;
  explicit H264Encoder(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Codes a whole closed GOP: exactly images.size() access units in decode order, the first an IDR
// coding picture 0; their `frame` fields are a permutation of 0..images.size()-1 (the identity
// when options.b_frames == 0). The convenience path used by the GIV encoder per segment and tier.
Status encode_gop(const H264Options& options, const std::vector<const PlanarImage*>& images,
                  std::vector<AccessUnit>* out);

// Per-macroblock quantizer offsets (16x16 macroblocks in raster order, (w+15)/16 per row) from
// the picture alone, with X, Y, Z in the three planes: each sample's step is the largest 3D
// distance to a 4-neighbour; a macroblock's offset is -strength * log2(its largest step / the
// median over macroblocks of that), clamped to [-max_offset, max_offset].
void mb_qp_offsets(const PlanarImage& image, double strength, double max_offset,
                   std::vector<float>* out);

// Annex B helpers (also used by tests).
// Calls fn(nal_type, begin, size) for every NAL unit (start code excluded) in `data`.
template <typename Fn>
void for_each_nal(const uint8_t* data, size_t size, Fn fn);
bool annexb_has_idr(const uint8_t* data, size_t size);

}  // namespace giv::enc

// ---- inline implementation of the template ----
namespace giv::enc {
namespace annexb_detail {
// Returns the offset just past the next start code (00 00 01 or 00 00 00 01) at or after `pos`,
// or `size` if none; *sc_begin receives where that start code begins.
inline size_t next_start(const uint8_t* d, size_t size, size_t pos, size_t* sc_begin) {
  for (size_t i = pos; i + 2 < size; ++i) {
    if (d[i] == 0 && d[i + 1] == 0 && d[i + 2] == 1) {
      *sc_begin = (i > pos && d[i - 1] == 0) ? i - 1 : i;
      return i + 3;
    }
  }
  *sc_begin = size;
  return size;
}
}  // namespace annexb_detail

template <typename Fn>
void for_each_nal(const uint8_t* data, size_t size, Fn fn) {
  size_t sc;
  size_t begin = annexb_detail::next_start(data, size, 0, &sc);
  while (begin < size) {
    size_t next_sc;
    const size_t next = annexb_detail::next_start(data, size, begin, &next_sc);
    size_t end = next_sc;
    while (end > begin && data[end - 1] == 0) --end;  // trailing zero bytes belong to no NAL
    if (end > begin) fn(data[begin] & 0x1F, data + begin, end - begin);
    begin = next;
  }
}
}  // namespace giv::enc

#endif  // GIV_ENC_H264_ENCODER_HPP
