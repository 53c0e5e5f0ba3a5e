#include "decode_util.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace giv::cli {

int exit_for_dec(giv_status st) {
  switch (st) {
    case GIV_OK:
    case GIV_END_OF_STREAM:
      return kExitOk;
    case GIV_ERR_NEED_MORE_DATA:
    case GIV_ERR_TRUNCATED:
    case GIV_ERR_CORRUPT:
    case GIV_ERR_UNSUPPORTED:
    case GIV_ERR_LIMIT:
    case GIV_ERR_INVALID_ARG:  // a picture from the file that does not fit its tier
    case GIV_ERR_OUT_OF_MEMORY:
      return kExitBadStream;
    default:
      return kExitInternal;
  }
}

// ---- GivInput
// ------------------------------------------------------------------------------------

GivInput::GivInput(const std::string& path) : path_(path) {
  if (path == "-") {
    file_ = stdin;
  } else {
    struct stat st;
    if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
      fail(kExitIo, "cannot read '" + path + "': it is a directory");
    file_ = std::fopen(path.c_str(), "rb");
    if (!file_) fail(kExitIo, "cannot open '" + path + "': " + std::strerror(errno));
    owned_ = true;
  }
  struct stat st;
  if (::fstat(fileno(file_), &st) == 0 && S_ISREG(st.st_mode)) {
    regular_ = true;
    size_ = uint64_t(st.st_size);
  }
}

GivInput::~GivInput() {
  if (owned_) std::fclose(file_);
}

size_t GivInput::read(uint8_t* buf, size_t n) {
  const size_t got = std::fread(buf, 1, n, file_);
  if (got < n && std::ferror(file_)) fail(kExitIo, "cannot read '" + path_ + "'");
  offset_ += got;
  return got;
}

void GivInput::seek(uint64_t offset) {
  if (!regular_ || fseeko(file_, off_t(offset), SEEK_SET) != 0)
    fail(kExitIo, "cannot seek in '" + path_ + "'");
  offset_ = offset;
}

bool GivInput::read_index(std::vector<uint8_t>* indx, uint64_t* index_offset) {
  if (!regular_ || size_ < 20) return false;
  const uint64_t back = offset_;
  uint8_t tail[20];
  seek(size_ - 20);
  bool ok = read(tail, 20) == 20;
  uint64_t at = GIV_NO_INDEX;
  ok = ok && giv_read_tail(tail, 20, &at) == GIV_OK && at != GIV_NO_INDEX && at < size_ - 20;
  // The INDX and TAIL: bounded by libdec's chunk limit, checked again by load_index.
  ok = ok && size_ - at <= (64u << 20) + 32;
  if (ok) {
    indx->resize(size_t(size_ - at));
    seek(at);
    ok = read(indx->data(), indx->size()) == indx->size();
    *index_offset = at;
  }
  seek(back);
  return ok;
}

giv_sequence_info probe_input(GivInput* in, std::vector<uint8_t>* head) {
  // The file header and SEQH take 8 + 12 + 16 + 8 * 8 bytes in 1.0; later minors may add fields.
  // A pipe cannot be re-read: it is not probed (tier_count 0), its decoders report instead.
  giv_sequence_info info{};
  if (!in->regular()) return info;
  head->resize(4096);
  const size_t n = in->read(head->data(), head->size());
  head->resize(n);
  in->seek(0);
  const giv_status st = giv_probe(head->data(), n, &info);
  if (st == GIV_ERR_NEED_MORE_DATA)
    fail(kExitBadStream, "'" + in->path() + "' is truncated: it ends inside its headers");
  if (st != GIV_OK)
    fail(exit_for_dec(st),
         "'" + in->path() + "' is not a readable GIV file (" + giv_status_name(st) + ")");
  return info;
}

// ---- TierDecoder
// ---------------------------------------------------------------------------------

TierDecoder::TierDecoder(std::string name, uint32_t tier, bool pictures, bool recover)
    : name_(std::move(name)), tier_(tier), pictures_(pictures), recover_(recover) {
  if (giv_decoder_create(nullptr, &dec_) != GIV_OK) fail(kExitInternal, "cannot create a decoder");
  if (pictures_ && giv_avc_create(1, &avc_) != GIV_OK)
    fail(kExitCodec, "cannot create the H.264 decoder (libavcodec)");
}

TierDecoder::~TierDecoder() {
  giv_avc_destroy(&avc_);
  giv_decoder_destroy(&dec_);
}

bool TierDecoder::start_stream() {
  if (info_.tier_count) return true;
  const giv_status s = giv_decoder_get_info(dec_, &info_);
  if (s == GIV_ERR_NEED_MORE_DATA) return false;
  if (s != GIV_OK) {
    stream_error(s, giv_decoder_last_error(dec_));
    return false;
  }
  if (tier_ >= info_.tier_count) {
    failed_ = true;
    status_ = GIV_ERR_INVALID_ARG;
    error_ = name_ + ": the file has " + std::to_string(info_.tier_count) + " tier(s)";
    return false;
  }
  const giv_status t = giv_decoder_select_tier(dec_, tier_);
  if (t != GIV_OK) {
    failed_ = true;
    status_ = t;
    error_ = name_ + ": tier " + std::to_string(tier_) + " (grid " +
             std::to_string(info_.tiers[tier_].grid_size) + ") exceeds the decoder's limits";
    return false;
  }
  return true;
}

bool TierDecoder::start(const uint8_t* head, size_t size) {
  const giv_status s = giv_decoder_push(dec_, head, size, nullptr);
  if (s != GIV_OK) {
    failed_ = true;
    status_ = s;
    error_ = name_ + ": " + giv_decoder_last_error(dec_);
    return false;
  }
  return start_stream();
}

void TierDecoder::load_index(const std::vector<uint8_t>& indx) {
  if (giv_decoder_load_index(dec_, indx.data(), indx.size()) != GIV_OK)
    warnings_.push_back(name_ + ": index ignored: " + giv_decoder_last_error(dec_));
}

uint64_t TierDecoder::seek(uint32_t frame) {
  uint64_t offset = 0;
  if (giv_decoder_seek(dec_, frame, &offset) != GIV_OK)
    fail(kExitInternal, name_ + ": seek: " + giv_decoder_last_error(dec_));
  if (avc_) giv_avc_reset(avc_);
  segment_offset_ = offset;
  return offset;
}

void TierDecoder::stream_error(giv_status st, const std::string& what) {
  const std::string msg = name_ + ": " + what;
  if (pictures_ && avc_) {  // what is in the H.264 decoder came from good access units
    if (giv_avc_flush(avc_) == GIV_OK) drain_pictures(true);
    giv_avc_reset(avc_);
  }
  if (!recover_ || st == GIV_ERR_OUT_OF_MEMORY || st == GIV_ERR_INTERNAL) {
    failed_ = true;
    status_ = st;
    error_ = msg;
    return;
  }
  // Damage again before any access unit came through (e.g. the segment found is the damaged one
  // itself): the same loss, the scan goes on further.
  if (losses_.empty() || losses_.back().resumed_frame >= 0)
    losses_.push_back({msg, uint32_t(last_frame_ + 1), -1});
  scanning_ = true;
  scan_from_ = segment_offset_ + 1;  // the next segment after the one that failed
}

void TierDecoder::drain_pictures(bool flushing) {
  for (;;) {
    giv_picture pic;
    uint32_t frame = 0;
    giv_status s = giv_avc_receive(avc_, &pic, &frame);
    if (s == GIV_ERR_NEED_MORE_DATA || s == GIV_END_OF_STREAM) return;
    if (s != GIV_OK) {
      if (flushing) return;
      return stream_error(s, "H.264 decoding failed (" + std::string(giv_status_name(s)) +
                                 "): the picture does not fit tier " + std::to_string(tier_));
    }
    giv_mesh m = {positions_.data(), max_v_, indices_.data(), max_t_, nullptr, 0, 0};
    s = giv_decoder_reconstruct(dec_, frame, &pic, &m);
    if (s != GIV_OK) {
      if (flushing) continue;
      return stream_error(
          s, std::string("frame ") + std::to_string(frame) + ": " + giv_decoder_last_error(dec_));
    }
    giv_avc_mesh out = {frame, positions_.data(), m.vertex_count, indices_.data(),
                        m.triangle_count};
    if (on_mesh) on_mesh(frame, out);
  }
}

void TierDecoder::drain_units() {
  for (;;) {
    if (failed_ || scanning_) return;
    giv_access_unit au;
    const giv_status s = giv_decoder_next_access_unit(dec_, &au);
    if (s == GIV_ERR_NEED_MORE_DATA) return;
    if (s == GIV_END_OF_STREAM) {
      ended_ = true;
      if (pictures_) {
        if (giv_avc_flush(avc_) == GIV_OK) drain_pictures(false);
      }
      return;
    }
    if (s != GIV_OK) return stream_error(s, giv_decoder_last_error(dec_));
    giv_frame_info fi;
    if (giv_decoder_get_frame_info(dec_, au.frame, &fi) == GIV_OK)
      segment_offset_ = fi.segment_offset;
    if (!losses_.empty() && losses_.back().resumed_frame < 0)
      losses_.back().resumed_frame = au.frame;
    last_frame_ = std::max<int64_t>(last_frame_, au.frame);
    if (on_unit) on_unit(au, dec_);
    if (!pictures_) continue;
    if (max_v_ == 0) {
      if (giv_decoder_mesh_capacity(dec_, tier_, &max_v_, &max_t_) != GIV_OK)
        return stream_error(GIV_ERR_INTERNAL, "mesh capacity");
      positions_.resize(size_t(max_v_) * 3);
      indices_.resize(size_t(max_t_) * 3);
      const uint32_t n = info_.tiers[tier_].grid_size;
      if (giv_avc_set_picture_size(avc_, n, n) != GIV_OK)
        return stream_error(GIV_ERR_INTERNAL, "picture size");
    }
    const giv_status h = giv_avc_send(avc_, au.data, au.size, au.frame);
    if (h != GIV_OK)
      return stream_error(h, "H.264 decoding of frame " + std::to_string(au.frame) + " failed (" +
                                 giv_status_name(h) + ")");
    drain_pictures(false);
  }
}

void TierDecoder::scan(const uint8_t* window, size_t size, uint64_t window_offset) {
  while (scanning_) {
    if (scan_from_ < window_offset) scan_from_ = window_offset;  // older bytes are gone
    const uint64_t end = window_offset + size;
    if (scan_from_ >= end) return;
    const uint8_t* p = window + (scan_from_ - window_offset);
    size_t pos = 0;
    const giv_status s = giv_find_segment(p, size_t(end - scan_from_), &pos);
    if (s != GIV_OK) {
      scan_from_ += pos;
      return;
    }
    const uint64_t at = scan_from_ + pos;
    if (giv_decoder_resync(dec_, at) != GIV_OK) {
      scan_from_ = at + 1;
      continue;
    }
    scanning_ = false;
    segment_offset_ = at;
    scan_from_ = at + 1;
    const giv_status ps =
        giv_decoder_push(dec_, window + (at - window_offset), size_t(end - at), nullptr);
    if (ps != GIV_OK) {
      stream_error(ps, giv_decoder_last_error(dec_));
      continue;
    }
    drain_units();
  }
}

void TierDecoder::feed(const uint8_t* window, size_t size, uint64_t window_offset,
                       uint64_t piece_offset) {
  if (failed_ || ended_) return;
  if (!scanning_) {
    const size_t skip = size_t(piece_offset - window_offset);
    const giv_status s = giv_decoder_push(dec_, window + skip, size - skip, nullptr);
    if (s != GIV_OK)
      stream_error(s, giv_decoder_last_error(dec_));
    else if (start_stream())
      drain_units();
  }
  if (scanning_) scan(window, size, window_offset);
}

void TierDecoder::end() {
  if (failed_ || ended_) return;
  if (scanning_) {  // no segment after the damage: the rest is lost
    scanning_ = false;
    ended_ = true;
    return;
  }
  const giv_status s = giv_decoder_end_of_input(dec_);
  if (s != GIV_OK) {
    stream_error(s, giv_decoder_last_error(dec_));
  } else {
    drain_units();
  }
  if (scanning_) scanning_ = false;
  ended_ = true;
}

void feed_all(GivInput* in, const std::vector<TierDecoder*>& decoders, uint64_t from) {
  constexpr size_t kPiece = 64 << 10;
  if (from) in->seek(from);
  std::vector<uint8_t> window;
  window.reserve(2 * kPiece);
  uint64_t window_offset = in->offset();
  std::vector<uint8_t> piece(kPiece);
  for (;;) {
    const size_t n = in->read(piece.data(), piece.size());
    if (n == 0) break;
    if (window.size() > kPiece) {  // keep the previous piece and the new one
      const size_t drop = window.size() - kPiece;
      window.erase(window.begin(), window.begin() + long(drop));
      window_offset += drop;
    }
    const uint64_t piece_offset = window_offset + window.size();
    window.insert(window.end(), piece.begin(), piece.begin() + long(n));
    bool busy = false;
    for (TierDecoder* d : decoders) {
      d->feed(window.data(), window.size(), window_offset, piece_offset);
      busy |= !d->done();
    }
    if (!busy) return;
  }
  for (TierDecoder* d : decoders) d->end();
}

uint32_t pick_tier(const giv_sequence_info& info, const Args& args, const char* option) {
  if (!args.has(option)) return 0;
  long long n = 0;
  try {
    n = parse_integer(args.str(option), 0, 65535, option);
  } catch (const Failure& f) {
    args.usage_error(f.message);
  }
  std::string sizes;
  for (uint32_t t = 0; t < info.tier_count; ++t) {
    if (info.tiers[t].grid_size == n) return t;
    sizes += (t ? ", " : "") + std::to_string(info.tiers[t].grid_size);
  }
  if (n < info.tier_count) return uint32_t(n);
  args.usage_error(std::string(option) + ": the file has no tier " + args.str(option) +
                   " (grid sizes " + sizes + "; indices 0.." + std::to_string(info.tier_count - 1) +
                   ")");
}

void to_trimesh(const giv_avc_mesh& m, enc::TriMesh* mesh) {
  mesh->V.resize(m.vertex_count);
  mesh->F.resize(m.triangle_count);
  for (uint32_t i = 0; i < m.vertex_count; ++i)
    mesh->V[i] =
        Eigen::Vector3d(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]);
  for (uint32_t i = 0; i < m.triangle_count; ++i)
    mesh->F[i] = {int(m.indices[3 * i]), int(m.indices[3 * i + 1]), int(m.indices[3 * i + 2])};
}

}  // namespace giv::cli
