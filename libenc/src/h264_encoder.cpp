#include "h264_encoder.hpp"

#include <cstddef>  // format.h uses size_t without including it

#include "format.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavutil/error.h>
#include <libavutil/frame.h>
#include <libavutil/opt.h>
#include <libavutil/pixfmt.h>
}

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace giv::enc {
namespace {

std::string av_err(int e) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(e, buf, sizeof buf);
  return buf;
}

Status codec_error(const std::string& what, int e) {
  return Status(StatusCode::kCodecError, "h264: " + what + ": " + av_err(e));
}

// Copies the byte stream without its SEI NAL units (start code included), keeping all other bytes.
void strip_sei_into(const uint8_t* d, size_t n, std::vector<uint8_t>* out) {
  out->clear();
  out->reserve(n);
  size_t sc;
  size_t payload = annexb_detail::next_start(d, n, 0, &sc);
  if (sc > 0) out->insert(out->end(), d, d + sc);  // leading bytes before the first start code
  while (sc < n) {
    size_t next_sc;
    const size_t next_payload = annexb_detail::next_start(d, n, payload, &next_sc);
    const bool sei = payload < n && (d[payload] & 0x1F) == 6;
    if (!sei) out->insert(out->end(), d + sc, d + next_sc);
    sc = next_sc;
    payload = next_payload;
  }
}

// Luma tiles (fmt::luma_tile_origin): coordinate c of sample (x, y) at luma (c * P + x, y), the
// padding repeating the tile's last column and row (their blocks then predict from the tile's
// edge almost for free), chroma constant 128.
void pack_luma_tiles(const PlanarImage& img, AVFrame* f) {
  const uint32_t n = uint32_t(img.width), p = fmt::luma_tile_pitch(n);
  for (uint32_t c = 0; c < 3; ++c) {
    uint32_t col, row;
    fmt::luma_tile_origin(c, n, &col, &row);
    const uint16_t* src = img.plane[c].data();
    for (uint32_t y = 0; y < p; ++y) {
      const uint16_t* s = src + size_t(std::min(y, n - 1)) * n;
      uint8_t* d = f->data[0] + size_t(row + y) * f->linesize[0] + col;
      for (uint32_t x = 0; x < n; ++x) d[x] = uint8_t(std::min<uint16_t>(s[x], 255));
      for (uint32_t x = n; x < p; ++x) d[x] = d[n - 1];
    }
  }
  for (int c = 1; c < 3; ++c)
    for (int y = 0; y < f->height / 2; ++y)
      std::memset(f->data[c] + size_t(y) * f->linesize[c], 128, size_t(f->width / 2));
}

// Per-macroblock offsets of the N x N image (raster, ceil(N/16) per row) spread over the tiles:
// each tile is P = 16 * ceil(N / 16) wide, so its macroblocks are the image's; all three tiles
// take the offsets of the sample steps (which mix the three coordinates, as one 4:4:4 macroblock
// does). Macroblocks outside the tiles (none for the strip) get the coarsest offset.
void tile_offsets(int n, double max_offset, std::vector<float>* off) {
  const uint32_t tm = fmt::luma_tile_pitch(uint32_t(n)) / 16;
  const uint32_t mbx = fmt::luma_tiles_width(uint32_t(n)) / 16;
  const uint32_t mby = fmt::luma_tiles_height(uint32_t(n)) / 16;
  std::vector<float> out(size_t(mbx) * mby, float(max_offset));
  for (uint32_t c = 0; c < 3; ++c) {
    uint32_t col, row;
    fmt::luma_tile_origin(c, uint32_t(n), &col, &row);
    for (uint32_t y = 0; y < tm; ++y)
      for (uint32_t x = 0; x < tm; ++x)
        out[size_t(row / 16 + y) * mbx + col / 16 + x] = (*off)[size_t(y) * tm + x];
  }
  off->swap(out);
}

}  // namespace

void mb_qp_offsets(const PlanarImage& img, double strength, double max_offset,
                   std::vector<float>* out) {
  const int w = img.width, h = img.height, mbx = (w + 15) / 16, mby = (h + 15) / 16;
  out->assign(size_t(mbx) * mby, 0.f);
  if (!(strength > 0) || w < 1 || h < 1) return;
  auto dist = [&](size_t a, size_t b) {
    double d2 = 0;
    for (int c = 0; c < 3; ++c) {
      const double e = double(img.plane[c][a]) - double(img.plane[c][b]);
      d2 += e * e;
    }
    return std::sqrt(d2);
  };
  // Largest step per macroblock over the 4-neighbour pairs touching it: each pair once, for the
  // macroblocks of both samples.
  std::vector<double> step(out->size(), 0.0);
  auto raise = [&](int x, int y, double s) {
    double& m = step[size_t(y / 16) * mbx + x / 16];
    m = std::max(m, s);
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      if (x + 1 < w) {
        const double s = dist(i, i + 1);
        raise(x, y, s), raise(x + 1, y, s);
      }
      if (y + 1 < h) {
        const double s = dist(i, i + w);
        raise(x, y, s), raise(x, y + 1, s);
      }
    }
  std::vector<double> sorted = step;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double ref = std::max(sorted[sorted.size() / 2], 1e-9);
  for (size_t i = 0; i < step.size(); ++i) {
    const double o = -strength * std::log2(std::max(step[i], 1e-9) / ref);
    (*out)[i] = float(std::clamp(o, -max_offset, max_offset));
  }
}

bool annexb_has_idr(const uint8_t* data, size_t size) {
  bool idr = false;
  for_each_nal(data, size, [&](int type, const uint8_t*, size_t) { idr |= type == 5; });
  return idr;
}

struct H264Encoder::Impl {
  H264Options opt;
  AVCodecContext* ctx = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* pkt = nullptr;
  int64_t next_pts = 0;
  bool flushed = false;
  bool offsets = false;  // per-macroblock quantizer offsets (mb_offset_strength)

  ~Impl() {
    av_packet_free(&pkt);
    av_frame_free(&frame);
    avcodec_free_context(&ctx);
  }

  Status drain(std::vector<AccessUnit>* out) {
    for (;;) {
      const int r = avcodec_receive_packet(ctx, pkt);
      if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return Status::ok();
      if (r < 0) return codec_error("receive_packet", r);
      AccessUnit au;
      if (opt.strip_sei) {
        strip_sei_into(pkt->data, pkt->size, &au.bytes);
      } else {
        au.bytes.assign(pkt->data, pkt->data + pkt->size);
      }
      au.idr = annexb_has_idr(au.bytes.data(), au.bytes.size());
      au.frame = pkt->pts;
      av_packet_unref(pkt);
      if (au.bytes.empty()) return Status(StatusCode::kCodecError, "h264: empty access unit");
      out->push_back(std::move(au));
    }
  }
};

H264Encoder::H264Encoder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
H264Encoder::~H264Encoder() = default;

std::string H264Encoder::version() {
  const AVCodec* c = avcodec_find_encoder_by_name("libx264");
  return c ? std::string(c->name) + " via libavcodec " + LIBAVCODEC_IDENT : "libx264 not available";
}

StatusOr<std::unique_ptr<H264Encoder>> H264Encoder::create(const H264Options& o) {
  if (o.width < 1 || o.height < 1 || o.width > 8192 || o.height > 8192) {
    return Status(StatusCode::kInvalidArgument, "h264: bad picture size");
  }
  if (o.bit_depth != 8 && o.bit_depth != 10) {
    return Status(StatusCode::kInvalidArgument, "h264: bit depth must be 8 or 10");
  }
  if (!o.lossless) {
    if (o.rate == H264Options::Rate::kQp && (o.qp < 0 || o.qp > 51)) {
      return Status(StatusCode::kInvalidArgument, "h264: qp must be in [0, 51]");
    }
    if (o.rate == H264Options::Rate::kCrf && !(o.crf >= 0 && o.crf <= 51)) {
      return Status(StatusCode::kInvalidArgument, "h264: crf must be in [0, 51]");
    }
    if (o.rate == H264Options::Rate::kBitrate && o.bitrate_kbps <= 0) {
      return Status(StatusCode::kInvalidArgument, "h264: bitrate must be > 0 kbps");
    }
  }
  if (o.fps_num <= 0 || o.fps_den <= 0)
    return Status(StatusCode::kInvalidArgument, "h264: bad fps");
  if (o.b_frames < 0 || o.b_frames > 16)
    return Status(StatusCode::kInvalidArgument, "h264: b_frames must be in [0, 16]");
  const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
  if (!codec) return Status(StatusCode::kUnsupported, "h264: libavcodec has no libx264 encoder");

  auto impl = std::make_unique<Impl>();
  impl->opt = o;
  AVCodecContext* c = impl->ctx = avcodec_alloc_context3(codec);
  impl->frame = av_frame_alloc();
  impl->pkt = av_packet_alloc();
  if (!c || !impl->frame || !impl->pkt) return Status(StatusCode::kInternal, "h264: out of memory");

  if (o.luma_tiles) {
    if (o.width != o.height || o.bit_depth != 8)
      return Status(StatusCode::kInvalidArgument, "h264: luma tiles need a square 8-bit image");
    if (o.lossless)
      return Status(StatusCode::kInvalidArgument,
                    "h264: luma tiles (High profile) cannot be lossless: transform bypass needs "
                    "High 4:4:4 Predictive");
    c->width = int(fmt::luma_tiles_width(uint32_t(o.width)));
    c->height = int(fmt::luma_tiles_height(uint32_t(o.width)));
    c->pix_fmt = AV_PIX_FMT_YUV420P;
  } else {
    c->width = o.width;
    c->height = o.height;
    c->pix_fmt = o.bit_depth == 10 ? AV_PIX_FMT_YUV444P10LE : AV_PIX_FMT_YUV444P;
  }
  c->time_base = AVRational{o.fps_den, o.fps_num};
  c->framerate = AVRational{o.fps_num, o.fps_den};
  c->max_b_frames = o.b_frames;
  c->gop_size = 1 << 30;  // one IDR at the start; later ones only when forced
  c->keyint_min = 1;
  c->thread_count = std::max(1, o.threads);
  c->color_range = AVCOL_RANGE_JPEG;  // full range: x264 must not treat samples as video levels
  // No AV_CODEC_FLAG_GLOBAL_HEADER: x264 then repeats SPS/PPS in-band before every IDR.

  auto set = [&](const char* k, const char* v) -> Status {
    const int r = av_opt_set(c->priv_data, k, v, 0);
    if (r < 0) return codec_error(std::string("option ") + k + "=" + v, r);
    return Status::ok();
  };
  GIV_RETURN_IF_ERROR(set("preset", o.preset.c_str()));
  GIV_RETURN_IF_ERROR(set("tune", "psnr"));  // psy off: the three planes get equal quality
  GIV_RETURN_IF_ERROR(set("forced-idr", "1"));
  if (o.luma_tiles) GIV_RETURN_IF_ERROR(set("profile", "high"));
  // x264 ignores quant offsets at constant qp (it turns AQ off). Constant rate factor with qcomp 1
  // and no mb-tree gives the same quantizer per frame type (bit-identical output when all offsets
  // are 0), except that the first I picture is not lowered by ipratio: encode() adds that offset.
  // AQ must be on for the offsets to apply: a negligible strength (< 0.002 qp); subme 10 (QP-RD,
  // which needs AQ) would move the quantizers itself, so it stays at 9 as at constant qp.
  const int crf = o.qp - 6 * (o.bit_depth - 8);
  impl->offsets =
      !o.lossless && o.rate == H264Options::Rate::kQp && o.mb_offset_strength > 0 && crf >= 0;
  std::string extra;
  if (impl->offsets) {
    GIV_RETURN_IF_ERROR(set("crf", std::to_string(crf).c_str()));
    extra = ":qcomp=1:mbtree=0:aq-mode=1:aq-strength=0.0001";
    if (o.preset == "veryslow" || o.preset == "placebo") extra += ":subme=9";
  } else if (o.lossless || o.rate == H264Options::Rate::kQp) {
    GIV_RETURN_IF_ERROR(set("qp", std::to_string(o.lossless ? 0 : o.qp).c_str()));
  } else if (o.rate == H264Options::Rate::kCrf) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3f", o.crf);
    GIV_RETURN_IF_ERROR(set("crf", buf));
  } else {
    // Average bitrate with a VBV of that rate and a buffer of vbv_frames (at most one second), as
    // streaming ladders are specified. Plain 1-pass ABR starts far below its target and every
    // segment is a fresh x264 session, so it never converges: Samba, 128 tier, 200 kbit/s (833 B
    // per frame at 30 frames/s) gave 327 B per frame in 30-frame segments, 626 B in one 175-frame
    // segment; with the VBV, 834.
    c->bit_rate = int64_t(o.bitrate_kbps) * 1000;
    c->rc_max_rate = c->bit_rate;
    double seconds = 1;
    if (o.vbv_frames > 0) seconds = std::min(1.0, double(o.vbv_frames) * o.fps_den / o.fps_num);
    c->rc_buffer_size = int(std::clamp<double>(double(c->bit_rate) * seconds, 1.0,
                                               double(std::numeric_limits<int>::max())));
  }
  // scenecut off: no spontaneous I/IDR inside a segment; sliced threads off for determinism.
  GIV_RETURN_IF_ERROR(set("x264-params", ("scenecut=0:sliced-threads=0:log=-1" + extra).c_str()));

  const int r = avcodec_open2(c, codec, nullptr);
  if (r < 0) return codec_error("avcodec_open2", r);

  AVFrame* f = impl->frame;
  f->format = c->pix_fmt;
  f->width = c->width;
  f->height = c->height;
  const int ar = av_frame_get_buffer(f, 0);
  if (ar < 0) return codec_error("av_frame_get_buffer", ar);
  return std::unique_ptr<H264Encoder>(new H264Encoder(std::move(impl)));
}

Status H264Encoder::encode(const PlanarImage& img, bool force_idr, std::vector<AccessUnit>* out) {
  Impl& m = *impl_;
  if (m.flushed) return Status(StatusCode::kInvalidArgument, "h264: encode after flush");
  if (img.width != m.opt.width || img.height != m.opt.height) {
    return Status(StatusCode::kInvalidArgument, "h264: picture size differs from the encoder's");
  }
  const size_t n = size_t(img.width) * img.height;
  for (int p = 0; p < 3; ++p) {
    if (img.plane[p].size() != n) return Status(StatusCode::kInvalidArgument, "h264: plane size");
  }
  // The encoder may still reference the previous buffer (lookahead): get a writable one.
  int r = av_frame_make_writable(m.frame);
  if (r < 0) return codec_error("av_frame_make_writable", r);
  const uint16_t maxv = uint16_t((1u << m.opt.bit_depth) - 1);
  if (m.opt.luma_tiles) {
    pack_luma_tiles(img, m.frame);
  } else {
    for (int p = 0; p < 3; ++p) {
      const uint16_t* src = img.plane[p].data();
      for (int y = 0; y < img.height; ++y) {
        const uint16_t* s = src + size_t(y) * img.width;
        if (m.opt.bit_depth == 10) {
          auto* d =
              reinterpret_cast<uint16_t*>(m.frame->data[p] + size_t(y) * m.frame->linesize[p]);
          for (int x = 0; x < img.width; ++x) d[x] = std::min(s[x], maxv);
        } else {
          uint8_t* d = m.frame->data[p] + size_t(y) * m.frame->linesize[p];
          for (int x = 0; x < img.width; ++x) d[x] = uint8_t(std::min(s[x], maxv));
        }
      }
    }
  }
  av_frame_remove_side_data(m.frame, AV_FRAME_DATA_REGIONS_OF_INTEREST);
  if (m.offsets) {
    // libavcodec hands regions of interest to x264 as quant offsets: one region per macroblock.
    std::vector<float> off;
    mb_qp_offsets(img, m.opt.mb_offset_strength, m.opt.mb_offset_max, &off);
    if (m.opt.luma_tiles) tile_offsets(img.width, m.opt.mb_offset_max, &off);
    if (force_idr || m.next_pts == 0) {
      const float ipratio = float(6 * std::log2(1.4));  // x264's default ipratio, as at constant qp
      for (float& v : off) v -= ipratio;
    }
    AVFrameSideData* sd = av_frame_new_side_data(m.frame, AV_FRAME_DATA_REGIONS_OF_INTEREST,
                                                 off.size() * sizeof(AVRegionOfInterest));
    if (!sd) return Status(StatusCode::kInternal, "h264: out of memory");
    auto* roi = reinterpret_cast<AVRegionOfInterest*>(sd->data);
    const int mbx = (m.frame->width + 15) / 16;
    const int qp_range = 51 + 6 * (m.opt.bit_depth - 8);  // qoffset 1 means +qp_range
    for (size_t i = 0; i < off.size(); ++i) {
      roi[i].self_size = sizeof(AVRegionOfInterest);
      roi[i].left = int(i % mbx) * 16;
      roi[i].top = int(i / mbx) * 16;
      roi[i].right = roi[i].left + 16;
      roi[i].bottom = roi[i].top + 16;
      roi[i].qoffset = AVRational{int(std::lround(off[i] * 1000)), qp_range * 1000};
    }
  }
  m.frame->pts = m.next_pts++;
  m.frame->pict_type = (force_idr || m.frame->pts == 0) ? AV_PICTURE_TYPE_I : AV_PICTURE_TYPE_NONE;
  r = avcodec_send_frame(m.ctx, m.frame);
  if (r < 0) return codec_error("send_frame", r);
  return m.drain(out);
}

Status H264Encoder::flush(std::vector<AccessUnit>* out) {
  Impl& m = *impl_;
  if (m.flushed) return Status::ok();
  m.flushed = true;
  const int r = avcodec_send_frame(m.ctx, nullptr);
  if (r < 0) return codec_error("flush", r);
  return m.drain(out);
}

Status encode_gop(const H264Options& options, const std::vector<const PlanarImage*>& images,
                  std::vector<AccessUnit>* out) {
  out->clear();
  if (images.empty()) return Status::ok();
  H264Options o = options;
  if (o.vbv_frames == 0) o.vbv_frames = int(std::min<size_t>(images.size(), 1 << 20));
  auto enc = H264Encoder::create(o);
  if (!enc.is_ok()) return enc.status();
  for (size_t i = 0; i < images.size(); ++i) {
    GIV_RETURN_IF_ERROR(enc.value()->encode(*images[i], i == 0, out));
  }
  GIV_RETURN_IF_ERROR(enc.value()->flush(out));
  if (out->size() != images.size()) {
    return Status(StatusCode::kCodecError, "h264: got " + std::to_string(out->size()) +
                                               " access units for " +
                                               std::to_string(images.size()) + " pictures");
  }
  std::vector<char> seen(out->size(), 0);
  for (const AccessUnit& au : *out) {
    if (au.frame < 0 || au.frame >= int64_t(out->size()) || seen[size_t(au.frame)]) {
      return Status(StatusCode::kCodecError, "h264: access unit frames are not a permutation");
    }
    seen[size_t(au.frame)] = 1;
  }
  if (!(*out)[0].idr || (*out)[0].frame != 0) {
    return Status(StatusCode::kCodecError, "h264: first access unit is not the IDR of picture 0");
  }
  return Status::ok();
}

}  // namespace giv::enc
