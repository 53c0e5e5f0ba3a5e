// zstd frame decoder (RFC 8878): frames, blocks, literals and sequences sections, sequence
// execution, XXH64 content checksum. All output goes straight into the caller's vector, so no
// separate window buffer exists; the window size only bounds match offsets.
#include "zstd_decoder.h"

#include <algorithm>
#include <memory>
#include <new>

#include "zstd_internal.h"

namespace giv::dec {
namespace zstd {

// ---- XXH64 (used by 3.1.1 Content_Checksum)
// ------------------------------------------------------
namespace {
constexpr uint64_t kP1 = 0x9E3779B185EBCA87ull, kP2 = 0xC2B2AE3D27D4EB4Full,
                   kP3 = 0x165667B19E3779F9ull, kP4 = 0x85EBCA77C2B2AE63ull,
                   kP5 = 0x27D4EB2F165667C5ull;
inline uint64_t rotl(uint64_t x, int r) {
  return (x << r) | (x >> (64 - r));
}
inline uint64_t xround(uint64_t acc, uint64_t in) {
  return rotl(acc + in * kP2, 31) * kP1;
}
inline uint64_t xmerge(uint64_t h, uint64_t v) {
  return (h ^ xround(0, v)) * kP1 + kP4;
}
}  // namespace

uint64_t xxh64(const uint8_t* p, size_t n, uint64_t seed) {
  const uint8_t* const end = p + n;
  uint64_t h;
  if (n >= 32) {
    uint64_t v0 = seed + kP1 + kP2, v1 = seed + kP2, v2 = seed, v3 = seed - kP1;
    for (; end - p >= 32; p += 32) {
      v0 = xround(v0, load64(p));
      v1 = xround(v1, load64(p + 8));
      v2 = xround(v2, load64(p + 16));
      v3 = xround(v3, load64(p + 24));
    }
    h = rotl(v0, 1) + rotl(v1, 7) + rotl(v2, 12) + rotl(v3, 18);
    h = xmerge(xmerge(xmerge(xmerge(h, v0), v1), v2), v3);
  } else {
    h = seed + kP5;
  }
  h += n;
  for (; end - p >= 8; p += 8) h = rotl(h ^ xround(0, load64(p)), 27) * kP1 + kP4;
  if (end - p >= 4) {
    h = rotl(h ^ uint64_t(load32(p)) * kP1, 23) * kP2 + kP3;
    p += 4;
  }
  for (; p < end; ++p) h = rotl(h ^ *p * kP5, 11) * kP1;
  h ^= h >> 33;
  h *= kP2;
  h ^= h >> 29;
  h *= kP3;
  return h ^ (h >> 32);
}

namespace {

constexpr uint32_t kFrameMagic = 0xFD2FB528u;
constexpr uint32_t kSkippableMagic = 0x184D2A50u;  // low 4 bits free
constexpr uint64_t kMaxWindow = uint64_t(1) << 27;
constexpr size_t kSlack = 32;  // literal buffer over-read room for 32-byte copies

// State that lives for one frame (tables and repeat offsets carry across its blocks).
struct Decoder {
  size_t max_output = 0;
  std::vector<uint8_t>* out = nullptr;
  Err err;
  // Per frame.
  size_t frame_start = 0;  // offset of this frame's first output byte in *out
  size_t frame_cap = 0;    // output may not extend past this offset
  bool fcs_known = false;
  uint64_t window = 0;
  size_t block_max = 0;
  uint32_t rep[3] = {1, 4, 8};
  bool have_huf = false, have_seq[3] = {false, false, false};
  HufTable huf;
  SeqTable seq[3];
  std::vector<uint8_t> lit;  // literals of the current block (+kSlack)
  size_t lit_size = 0;

  // Makes out->size() cover [0, want), capped at frame_cap; geometric growth keeps resizes rare.
  void reserve_output(size_t want) {
    want = std::min(want, frame_cap);
    if (out->size() >= want) return;
    const size_t n = fcs_known ? frame_cap : std::min(frame_cap, std::max(want, out->size() * 2));
    out->reserve(n);  // exact capacity: resize() alone may over-allocate
    out->resize(n);
  }
  // Error for an attempt to write past min(block limit, frame cap) at output offset pos.
  bool overflow(size_t pos, size_t len) {
    if (pos + len > frame_cap && !fcs_known) return err.fail(GIV_ERR_LIMIT, "output too large");
    if (pos + len > frame_cap) return err.corrupt("frame larger than its content size");
    return err.corrupt("block larger than the block maximum size");
  }
  size_t block_end(size_t pos) const { return std::min(pos + block_max, frame_cap); }

  bool literals(const uint8_t* src, size_t size, size_t* used);
  bool sequences(const uint8_t* src, size_t size, size_t* pos);
  bool block(const uint8_t* src, size_t size, size_t* pos);
  bool frame(const uint8_t* src, size_t size, size_t* used);
};

// 3.1.1.3.1 Literals section: fills lit[0..lit_size).
bool Decoder::literals(const uint8_t* src, size_t size, size_t* used) {
  if (size < 1) return err.corrupt("missing literals section");
  const unsigned type = src[0] & 3, sf = (src[0] >> 2) & 3;
  if (type < 2) {  // raw or RLE
    const size_t hs = sf == 1 ? 2 : sf == 3 ? 3 : 1;
    if (size < hs) return err.corrupt("literals header truncated");
    const size_t n = hs == 1 ? src[0] >> 3 : size_t(load_le(src, hs) >> 4);
    if (n > block_max) return err.corrupt("literals larger than the block maximum size");
    if (type == 0) {
      if (n > size - hs) return err.corrupt("raw literals overrun the block");
      std::memcpy(lit.data(), src + hs, n);
      *used = hs + n;
    } else {
      if (size < hs + 1) return err.corrupt("RLE literal missing");
      std::memset(lit.data(), src[hs], n);
      *used = hs + 1;
    }
    lit_size = n;
    return true;
  }
  // Compressed or treeless: regenerated and compressed sizes of 10, 10, 14 or 18 bits.
  const size_t hs = sf < 2 ? 3 : sf + 2;
  const unsigned bits = sf < 2 ? 10 : sf == 2 ? 14 : 18;
  if (size < hs) return err.corrupt("literals header truncated");
  const uint64_t h = load_le(src, unsigned(hs));
  const size_t n = size_t(h >> 4) & ((size_t(1) << bits) - 1);
  const size_t csize = size_t(h >> (4 + bits)) & ((size_t(1) << bits) - 1);
  if (n > block_max) return err.corrupt("literals larger than the block maximum size");
  if (csize > size - hs) return err.corrupt("compressed literals overrun the block");
  const uint8_t* p = src + hs;
  size_t tree = 0;
  if (type == 2) {
    tree = read_huffman_table(p, csize, &huf, &err);
    if (tree == 0) return false;
    have_huf = true;
  } else if (!have_huf) {
    return err.corrupt("treeless literals without a previous Huffman table");
  }
  if (!decode_huffman(huf, sf != 0, p + tree, csize - tree, lit.data(), n, &err)) return false;
  lit_size = n;
  *used = hs + csize;
  return true;
}

// 3.1.1.3.2 Sequences section and 3.1.1.4 sequence execution, writing at output offset *pos.
bool Decoder::sequences(const uint8_t* src, size_t size, size_t* pos) {
  uint8_t* const base = out->data();
  uint8_t* op = base + *pos;
  uint8_t* const oend = base + block_end(*pos);
  uint8_t* const bufend = base + out->size();
  const uint8_t* lp = lit.data();
  const uint8_t* const lend = lp + lit_size;
  const uint8_t* const fstart = base + frame_start;

  if (size < 1) return err.corrupt("missing sequences section");
  size_t nseq = src[0], hs = 1;
  if (nseq >= 128) {
    hs = nseq == 255 ? 3 : 2;
    if (size < hs) return err.corrupt("sequence count truncated");
    nseq = nseq == 255 ? src[1] + (size_t(src[2]) << 8) + 0x7F00 : ((nseq - 128) << 8) + src[1];
  }
  if (nseq > 0) {
    if (size < hs + 1) return err.corrupt("sequence modes missing");
    const unsigned modes = src[hs++];
    if (modes & 3) return err.corrupt("reserved bits set in sequence modes");
    for (int k = 0; k < 3; ++k) {  // LL, OF, ML tables in this order
      const unsigned mode = (modes >> (6 - 2 * k)) & 3;
      if (mode == 3) {
        if (!have_seq[k]) return err.corrupt("repeat sequence table without a previous one");
        continue;
      }
      const size_t n = read_seq_table(SeqKind(k), mode, src + hs, size - hs, &seq[k], &err);
      if (n == SIZE_MAX) return false;
      hs += n;
      have_seq[k] = true;
    }
    BitReader br;
    if (!br.init(src + hs, size - hs)) return err.corrupt("bad sequence bitstream");
    const SeqEntry* const tll = seq[kLiteralLength].e;
    const SeqEntry* const tof = seq[kOffset].e;
    const SeqEntry* const tml = seq[kMatchLength].e;
    BitReader::State bs = br.state();  // a local: output stores cannot alias it
    auto read = [&bs](unsigned n) { return BitReader::read(bs, n); };
    br.reload(bs);
    uint32_t sll = read(seq[kLiteralLength].log);
    uint32_t sof = read(seq[kOffset].log);
    uint32_t sml = read(seq[kMatchLength].log);
    const size_t frame_window = size_t(window);
    uint32_t r0 = rep[0], r1 = rep[1], r2 = rep[2];
    for (size_t i = 0; i < nseq; ++i) {
      const SeqEntry& ell = tll[sll];
      const SeqEntry& eof = tof[sof];
      const SeqEntry& eml = tml[sml];
      br.reload(bs);
      const uint32_t ofv = eof.value + read(eof.extra);  // <= 2^32 - 1
      const size_t ml = eml.value + read(eml.extra);
      br.reload(bs);
      const size_t ll = ell.value + read(ell.extra);
      if (i + 1 < nseq) {  // the last sequence does not update the states
        sll = ell.base + read(ell.nb);
        sml = eml.base + read(eml.nb);
        sof = eof.base + read(eof.nb);
      }
      // 3.1.1.5 Repeat offsets.
      uint32_t off;
      if (ofv > 3) {
        off = ofv - 3;
        r2 = r1;
        r1 = r0;
        r0 = off;
      } else {
        const unsigned idx = ofv - 1 + (ll == 0);
        if (idx == 0) {
          off = r0;
        } else {
          off = idx == 1 ? r1 : idx == 2 ? r2 : r0 - 1;
          if (off == 0) return err.corrupt("zero repeat offset");
          if (idx != 1) r2 = r1;
          r1 = r0;
          r0 = off;
        }
      }
      // Execution: ll literals, then a match of ml bytes at distance off.
      if (ll > size_t(lend - lp)) return err.corrupt("sequence uses more literals than decoded");
      if (ll + ml > size_t(oend - op)) return overflow(size_t(op - base), ll + ml);
      if (ll <= 32 && bufend - op >= 32) {
        std::memcpy(op, lp, 16);  // lit has kSlack bytes of padding
        std::memcpy(op + 16, lp + 16, 16);
      } else {
        std::memcpy(op, lp, ll);
      }
      op += ll;
      lp += ll;
      if (off > size_t(op - fstart) || off > frame_window)
        return err.corrupt("match offset beyond the window");
      const uint8_t* m = op - off;
      if (off >= 16 && (ml <= 256 || off < ml) && size_t(bufend - op) >= ml + 32) {
        uint8_t* const e = op + ml;  // 32 bytes a round, may over-copy; each memcpy is disjoint
        for (uint8_t* d = op; d < e; d += 32, m += 32) {
          std::memcpy(d, m, 16);
          std::memcpy(d + 16, m + 16, 16);
        }
        op = e;
      } else if (off >= ml) {
        std::memcpy(op, m, ml);
        op += ml;
      } else {  // overlapping: the copied prefix doubles each round and stays periodic
        uint8_t* const e = op + ml;
        while (op < e) {
          const size_t n = std::min(size_t(e - op), size_t(op - m));
          std::memcpy(op, m, n);
          op += n;
        }
      }
    }
    br.state() = bs;
    const int64_t left = br.remaining();
    if (left < 0) return err.corrupt("sequence bitstream read past its start");
    // libzstd before 1.5.6 also updates the states after the last sequence; bits left for that
    // update get a message of their own so that the fuzzer's comparison can tell them apart.
    if (left > 0 && left <= int64_t(tll[sll].nb) + tml[sml].nb + tof[sof].nb)
      return err.corrupt(
          "sequence bitstream has bits left for a state update after the last sequence");
    if (left != 0) return err.corrupt("sequence bitstream not fully consumed");
    rep[0] = r0;
    rep[1] = r1;
    rep[2] = r2;
  } else if (size != hs) {
    return err.corrupt("bytes after an empty sequences section");
  }
  const size_t rest = size_t(lend - lp);
  if (rest > size_t(oend - op)) return overflow(size_t(op - base), rest);
  if (rest) std::memcpy(op, lp, rest);
  *pos = size_t(op + rest - base);
  return true;
}

bool Decoder::block(const uint8_t* src, size_t size, size_t* pos) {
  if (lit.size() < block_max + kSlack) lit.resize(block_max + kSlack);
  reserve_output(*pos + block_max);
  size_t used = 0;
  if (!literals(src, size, &used)) return false;
  return sequences(src + used, size - used, pos);
}

// 3.1.1 Frame: header, blocks, optional checksum. *used = bytes of src consumed.
bool Decoder::frame(const uint8_t* src, size_t size, size_t* used) {
  if (size < 5) return err.fail(GIV_ERR_TRUNCATED, "frame header truncated");
  const unsigned fhd = src[4];
  const unsigned fcs_flag = fhd >> 6, single = (fhd >> 5) & 1, did_flag = fhd & 3;
  const bool checksum = (fhd >> 2) & 1;
  if (fhd & 8) return err.corrupt("reserved bit set in frame header");
  static constexpr unsigned kDidSize[4] = {0, 1, 2, 4};
  const unsigned fcs_size = fcs_flag == 0 ? single : 1u << fcs_flag;
  size_t p = 5;
  if (size < p + !single + kDidSize[did_flag] + fcs_size)
    return err.fail(GIV_ERR_TRUNCATED, "frame header truncated");
  if (!single) {
    const unsigned wd = src[p++];
    const uint64_t wbase = uint64_t(1) << (10 + (wd >> 3));
    window = wbase + (wbase >> 3) * (wd & 7);
  }
  const uint64_t did = load_le(src + p, kDidSize[did_flag]);
  p += kDidSize[did_flag];
  if (did != 0) return err.fail(GIV_ERR_UNSUPPORTED, "zstd dictionaries are not supported");
  uint64_t fcs = load_le(src + p, fcs_size) + (fcs_size == 2 ? 256 : 0);
  p += fcs_size;
  fcs_known = fcs_size != 0;
  if (single) window = fcs;
  // Window limit: 2^27, and no larger than the output limit rounded up to a power of two.
  uint64_t wcap = kMaxWindow;
  if (max_output < kMaxWindow) {
    wcap = 1024;
    while (wcap < max_output) wcap <<= 1;
  }
  if (window > wcap) return err.fail(GIV_ERR_LIMIT, "zstd window too large");
  frame_start = out->size();
  if (fcs_known && fcs > max_output - frame_start)
    return err.fail(GIV_ERR_LIMIT, "frame content size above the output limit");
  frame_cap = fcs_known ? frame_start + size_t(fcs) : max_output;
  block_max = size_t(std::min<uint64_t>(window, kMaxBlockSize));
  rep[0] = 1, rep[1] = 4, rep[2] = 8;
  have_huf = have_seq[0] = have_seq[1] = have_seq[2] = false;
  if (fcs_known) reserve_output(frame_cap);

  size_t pos = frame_start;  // output offset
  for (bool last = false; !last;) {
    if (size - p < 3) return err.fail(GIV_ERR_TRUNCATED, "block header truncated");
    const uint32_t bh = uint32_t(load_le(src + p, 3));
    p += 3;
    last = bh & 1;
    const unsigned type = (bh >> 1) & 3;
    const size_t bsize = bh >> 3;
    if (type == 3) return err.corrupt("reserved block type");
    const size_t in_size = type == 1 ? 1 : bsize;
    if (size - p < in_size) return err.fail(GIV_ERR_TRUNCATED, "block truncated");
    if (bsize > block_max) return err.corrupt("block larger than the block maximum size");
    if (type == 2) {
      if (!block(src + p, bsize, &pos)) return false;
    } else {
      if (bsize > frame_cap - pos) return overflow(pos, bsize);
      reserve_output(pos + bsize);
      if (bsize == 0) {  // out->data() may be null
      } else if (type == 0)
        std::memcpy(out->data() + pos, src + p, bsize);
      else
        std::memset(out->data() + pos, src[p], bsize);
      pos += bsize;
    }
    p += in_size;
  }
  out->resize(pos);
  if (fcs_known && pos != frame_cap) return err.corrupt("frame smaller than its content size");
  if (checksum) {
    if (size - p < 4) return err.fail(GIV_ERR_TRUNCATED, "checksum truncated");
    const uint32_t want = load32(src + p);
    p += 4;
    if (uint32_t(xxh64(out->data() + frame_start, pos - frame_start, 0)) != want)
      return err.corrupt("content checksum mismatch");
  }
  *used = p;
  return true;
}

}  // namespace
}  // namespace zstd

giv_status zstd_decompress(const uint8_t* src, size_t size, size_t max_output,
                           std::vector<uint8_t>* out, std::string* message) {
  auto finish = [&](giv_status s, const char* m) {
    if (message) *message = m;
    return s;
  };
  if (!out || (!src && size)) return finish(GIV_ERR_INVALID_ARG, "null argument");
  try {
    out->clear();
    if (size == 0) return finish(GIV_ERR_TRUNCATED, "empty zstd input");
    std::unique_ptr<zstd::Decoder> d(new zstd::Decoder);  // default-init: tables not zeroed
    d->max_output = max_output;
    d->out = out;
    for (size_t p = 0; p < size;) {
      if (size - p < 4) return finish(GIV_ERR_TRUNCATED, "frame magic truncated");
      const uint32_t magic = zstd::load32(src + p);
      if ((magic & 0xFFFFFFF0u) == zstd::kSkippableMagic) {
        if (size - p < 8) return finish(GIV_ERR_TRUNCATED, "skippable frame truncated");
        const uint32_t len = zstd::load32(src + p + 4);
        if (len > size - p - 8) return finish(GIV_ERR_TRUNCATED, "skippable frame truncated");
        p += 8 + size_t(len);
        continue;
      }
      if (magic != zstd::kFrameMagic) return finish(GIV_ERR_CORRUPT, "not a zstd frame");
      size_t used = 0;
      if (!d->frame(src + p, size - p, &used)) return finish(d->err.status, d->err.msg);
      p += used;
    }
    return finish(GIV_OK, "");
  } catch (const std::bad_alloc&) {
    return finish(GIV_ERR_OUT_OF_MEMORY, "out of memory");
  } catch (...) {
    return finish(GIV_ERR_INTERNAL, "unexpected exception");
  }
}

}  // namespace giv::dec
