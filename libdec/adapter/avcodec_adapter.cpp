// giv_dec_avcodec: libavcodec H.264 decoding for GIV access units, and a file-to-meshes loop.
#include "giv_dec_avcodec.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavutil/frame.h>
#include <libavutil/log.h>
#include <libavutil/pixfmt.h>
}

#include <algorithm>
#include <climits>
#include <cstdio>
#include <cstring>
#include <deque>
#include <new>
#include <string>
#include <vector>

struct giv_avc_decoder {
  AVCodecContext* ctx = nullptr;
  AVPacket* pkt = nullptr;
  AVFrame* out = nullptr;        // the frame handed out by the last receive
  std::deque<AVFrame*> pending;  // frames pulled early because send needed room
  bool draining = false;
  bool threads_multi = false;
  uint32_t width = 0, height = 0;  // giv_avc_set_picture_size; 0: any

  ~giv_avc_decoder() {
    for (AVFrame* f : pending) av_frame_free(&f);
    av_frame_free(&out);
    av_packet_free(&pkt);
    avcodec_free_context(&ctx);
  }
};

namespace {

giv_status open_codec(giv_avc_decoder* d, int threads) {
  const AVCodec* codec = avcodec_find_decoder(AV_CODEC_ID_H264);
  if (!codec) return GIV_ERR_UNSUPPORTED;
  d->ctx = avcodec_alloc_context3(codec);
  d->pkt = av_packet_alloc();
  d->out = av_frame_alloc();
  if (!d->ctx || !d->pkt || !d->out) return GIV_ERR_OUT_OF_MEMORY;
  d->ctx->thread_count = threads > 1 ? threads : 1;
  d->threads_multi = threads > 1;
  // Output each picture as soon as it is decoded (GIV streams have no B-frames).
  d->ctx->flags |= AV_CODEC_FLAG_LOW_DELAY;
  if (avcodec_open2(d->ctx, codec, nullptr) < 0) return GIV_ERR_UNSUPPORTED;
  return GIV_OK;
}

// Moves every frame libavcodec has ready into the pending queue.
giv_status pull_all(giv_avc_decoder* d) {
  for (;;) {
    AVFrame* f = av_frame_alloc();
    if (!f) return GIV_ERR_OUT_OF_MEMORY;
    const int r = avcodec_receive_frame(d->ctx, f);
    if (r < 0) {
      av_frame_free(&f);
      if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return GIV_OK;
      return GIV_ERR_CORRUPT;
    }
    d->pending.push_back(f);
  }
}

giv_status to_picture(const AVFrame* f, giv_picture* p) {
  int depth;
  switch (f->format) {
    case AV_PIX_FMT_YUV444P:
    case AV_PIX_FMT_YUVJ444P:
      depth = 8;
      break;
    case AV_PIX_FMT_YUV444P10:  // native endian: 2-byte samples as giv_picture wants
      depth = 10;
      break;
    default:
      return GIV_ERR_UNSUPPORTED;
  }
  std::memset(p, 0, sizeof *p);
  for (int i = 0; i < 3; ++i) {
    if (!f->data[i] || f->linesize[i] <= 0) return GIV_ERR_UNSUPPORTED;
    p->planes[i] = f->data[i];
    p->stride_bytes[i] = static_cast<size_t>(f->linesize[i]);
  }
  p->width = static_cast<uint32_t>(f->width);
  p->height = static_cast<uint32_t>(f->height);
  p->bit_depth = static_cast<uint8_t>(depth);
  return GIV_OK;
}

// Reads the picture size a sequence parameter set announces (H.264 7.3.2.1.1), so that a hostile
// one is refused before libavcodec allocates its tables for it. Bits are read from the NAL
// payload with emulation prevention bytes skipped; false when the SPS cannot be read that far.
class RbspBits {
 public:
  RbspBits(const uint8_t* p, size_t n) : p_(p), n_(n) {}
  bool ok() const { return ok_; }
  uint32_t u(int bits) {
    uint32_t v = 0;
    for (int i = 0; i < bits; ++i) v = v << 1 | bit();
    return v;
  }
  uint32_t ue() {
    int zeros = 0;
    while (ok_ && bit() == 0)
      if (++zeros > 31) ok_ = false;
    if (!ok_) return 0;
    return (uint32_t(1) << zeros) - 1 + u(zeros);
  }

 private:
  uint32_t bit() {
    if (bitpos_ == 0) {
      if (i_ >= n_) {
        ok_ = false;
        return 0;
      }
      if (zeros_ >= 2 && p_[i_] == 3) {  // emulation prevention byte
        zeros_ = 0;
        if (++i_ >= n_) {
          ok_ = false;
          return 0;
        }
      }
      cur_ = p_[i_++];
      zeros_ = cur_ == 0 ? zeros_ + 1 : 0;
      bitpos_ = 8;
    }
    --bitpos_;
    return (cur_ >> bitpos_) & 1;
  }
  const uint8_t* p_;
  size_t n_, i_ = 0;
  int bitpos_ = 0, zeros_ = 0;
  uint8_t cur_ = 0;
  bool ok_ = true;
};

bool sps_size(const uint8_t* nal, size_t n, uint32_t* width, uint32_t* height) {
  RbspBits r(nal, n);
  const uint32_t profile = r.u(8);
  r.u(16);  // constraint flags, level
  r.ue();   // seq_parameter_set_id
  static const uint32_t kHigh[] = {100, 110, 122, 244, 44, 83, 86, 118, 128, 138, 139, 134, 135};
  bool high = false;
  for (uint32_t h : kHigh) high |= profile == h;
  if (high) {
    const uint32_t chroma_format_idc = r.ue();
    if (chroma_format_idc == 3) r.u(1);  // separate_colour_plane_flag
    r.ue();
    r.ue();        // bit depths
    r.u(1);        // qpprime_y_zero_transform_bypass_flag
    if (r.u(1)) {  // seq_scaling_matrix_present_flag
      const int lists = chroma_format_idc == 3 ? 12 : 8;
      for (int i = 0; i < lists && r.ok(); ++i) {
        if (!r.u(1)) continue;
        const int size = i < 6 ? 16 : 64;
        int last = 8, next = 8;
        for (int j = 0; j < size && r.ok(); ++j) {
          if (next != 0) {
            const uint32_t code = r.ue();  // se(v): only its extent matters here
            const int32_t delta = code & 1 ? int32_t((code + 1) / 2) : -int32_t(code / 2);
            next = (last + delta + 256) % 256;
          }
          last = next == 0 ? last : next;
        }
      }
    }
  }
  r.ue();  // log2_max_frame_num_minus4
  const uint32_t poc = r.ue();
  if (poc == 0) {
    r.ue();
  } else if (poc == 1) {
    r.u(1);
    r.ue();
    r.ue();
    const uint32_t cycle = r.ue();
    if (cycle > 255) return false;
    for (uint32_t i = 0; i < cycle && r.ok(); ++i) r.ue();
  }
  r.ue();  // max_num_ref_frames
  r.u(1);  // gaps_in_frame_num_value_allowed_flag
  const uint64_t w = uint64_t(r.ue()) + 1, h = uint64_t(r.ue()) + 1;
  const uint32_t frame_mbs_only = r.u(1);
  if (!r.ok()) return false;
  *width = uint32_t(std::min<uint64_t>(w * 16, UINT32_MAX));
  *height = uint32_t(std::min<uint64_t>(h * 16 * (frame_mbs_only ? 1 : 2), UINT32_MAX));
  return true;
}

// GIV_ERR_CORRUPT if an SPS in the Annex B access unit announces more than width x height
// (rounded up to whole macroblocks).
giv_status check_sps(const uint8_t* data, size_t size, uint32_t width, uint32_t height) {
  for (size_t i = 0; i + 3 < size; ++i) {
    if (data[i] != 0 || data[i + 1] != 0 || data[i + 2] != 1) continue;
    const size_t start = i + 3;
    if ((data[start] & 0x1F) != 7) continue;
    uint32_t w = 0, h = 0;
    if (!sps_size(data + start + 1, size - start - 1, &w, &h)) return GIV_ERR_CORRUPT;
    if (w > (width + 15) / 16 * 16 || h > (height + 15) / 16 * 16) return GIV_ERR_CORRUPT;
  }
  return GIV_OK;
}

}  // namespace

extern "C" {

giv_status giv_avc_create(int threads, giv_avc_decoder** out) {
  if (!out) return GIV_ERR_INVALID_ARG;
  *out = nullptr;
  auto* d = new (std::nothrow) giv_avc_decoder();
  if (!d) return GIV_ERR_OUT_OF_MEMORY;
  const giv_status s = open_codec(d, threads);
  if (s != GIV_OK) {
    delete d;
    return s;
  }
  *out = d;
  return GIV_OK;
}

void giv_avc_destroy(giv_avc_decoder** dec) {
  if (!dec || !*dec) return;
  delete *dec;
  *dec = nullptr;
}

giv_status giv_avc_set_picture_size(giv_avc_decoder* d, uint32_t width, uint32_t height) {
  if (!d || (width == 0) != (height == 0) || width > 65536 || height > 65536)
    return GIV_ERR_INVALID_ARG;
  d->width = width;
  d->height = height;
  // libavcodec checks max_pixels when a parameter set sets the dimensions, before it allocates;
  // its buffers are padded (the width to a multiple of up to 64 samples, the height of 16 or 32),
  // so the bound leaves room for that; receive checks the exact size.
  d->ctx->max_pixels = width ? (int64_t(width) + 128) * (int64_t(height) + 64) : INT_MAX;
  return GIV_OK;
}

giv_status giv_avc_send(giv_avc_decoder* d, const uint8_t* data, size_t size, uint32_t frame) {
  if (!d || !data || size == 0 || size > (1u << 30)) return GIV_ERR_INVALID_ARG;
  if (d->draining) return GIV_ERR_INVALID_ARG;  // receive until GIV_END_OF_STREAM first
  if (d->width) {
    const giv_status s = check_sps(data, size, d->width, d->height);
    if (s != GIV_OK) return s;
  }
  if (av_new_packet(d->pkt, static_cast<int>(size)) < 0) return GIV_ERR_OUT_OF_MEMORY;
  std::memcpy(d->pkt->data, data, size);
  d->pkt->pts = frame;
  d->pkt->dts = frame;
  int r = avcodec_send_packet(d->ctx, d->pkt);
  if (r == AVERROR(EAGAIN)) {  // output full: park the ready pictures and retry once
    const giv_status s = pull_all(d);
    if (s != GIV_OK) {
      av_packet_unref(d->pkt);
      return s;
    }
    r = avcodec_send_packet(d->ctx, d->pkt);
  }
  av_packet_unref(d->pkt);
  if (r == AVERROR(ENOMEM)) return GIV_ERR_OUT_OF_MEMORY;
  if (r < 0) return GIV_ERR_CORRUPT;
  return GIV_OK;
}

giv_status giv_avc_receive(giv_avc_decoder* d, giv_picture* picture, uint32_t* frame) {
  if (!d || !picture) return GIV_ERR_INVALID_ARG;
  av_frame_unref(d->out);
  if (!d->pending.empty()) {
    AVFrame* f = d->pending.front();
    d->pending.pop_front();
    av_frame_move_ref(d->out, f);
    av_frame_free(&f);
  } else {
    const int r = avcodec_receive_frame(d->ctx, d->out);
    if (r == AVERROR(EAGAIN)) return GIV_ERR_NEED_MORE_DATA;
    if (r == AVERROR_EOF) {
      avcodec_flush_buffers(d->ctx);  // ready for the next stream
      d->draining = false;
      return GIV_END_OF_STREAM;
    }
    if (r < 0) return GIV_ERR_CORRUPT;
  }
  int64_t pts = d->out->pts;
  if (pts == AV_NOPTS_VALUE) pts = d->out->best_effort_timestamp;
  if (frame) *frame = pts >= 0 && pts <= int64_t(UINT32_MAX) ? static_cast<uint32_t>(pts) : 0;
  if (d->width && (uint32_t(d->out->width) != d->width || uint32_t(d->out->height) != d->height))
    return GIV_ERR_CORRUPT;
  return to_picture(d->out, picture);
}

giv_status giv_avc_flush(giv_avc_decoder* d) {
  if (!d) return GIV_ERR_INVALID_ARG;
  if (d->draining) return GIV_OK;
  const int r = avcodec_send_packet(d->ctx, nullptr);
  if (r < 0 && r != AVERROR_EOF) return GIV_ERR_INTERNAL;
  d->draining = true;
  return GIV_OK;
}

void giv_avc_reset(giv_avc_decoder* d) {
  if (!d) return;
  for (AVFrame* f : d->pending) av_frame_free(&f);
  d->pending.clear();
  av_frame_unref(d->out);
  avcodec_flush_buffers(d->ctx);
  d->draining = false;
}

}  // extern "C"
