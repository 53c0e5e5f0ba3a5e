// zstd Huffman literals: tree description (RFC 8878 4.2.1) and 1- or 4-stream decoding (4.2.2).
#include "zstd_internal.h"

namespace giv::dec::zstd {
namespace {

constexpr unsigned kMaxWeights = 255;  // the last symbol's weight is implied, 256 symbols at most

// 4.2.1.2 FSE-compressed weights: two interleaved states over one backward bitstream.
bool read_fse_weights(const uint8_t* src, size_t size, uint8_t* w, unsigned* n, Err* err) {
  int16_t counts[256];
  unsigned nsym = 0, log = 0;
  const size_t hdr = read_fse_counts(src, size, 6, 255, counts, &nsym, &log, err);
  if (hdr == 0) return false;
  FseEntry t[64];
  if (!build_fse_table(counts, nsym, log, t, err)) return false;
  BitReader br;
  if (!br.init(src + hdr, size - hdr)) return err->corrupt("bad Huffman weight bitstream");
  br.reload();
  unsigned s[2];
  s[0] = br.read(log);
  s[1] = br.read(log);
  unsigned k = 0;
  // Alternate states; once an update reads past the stream start, the other state's symbol is
  // the last one.
  for (unsigned i = 0;; i ^= 1) {
    if (k >= kMaxWeights) return err->corrupt("too many Huffman weights");
    const FseEntry& e = t[s[i]];
    w[k++] = e.sym;
    s[i] = e.base + br.read(e.nb);
    br.reload();
    if (br.remaining() < 0) {
      if (k >= kMaxWeights) return err->corrupt("too many Huffman weights");
      w[k++] = t[s[i ^ 1]].sym;
      break;
    }
  }
  *n = k;
  return true;
}

}  // namespace

size_t read_huffman_table(const uint8_t* src, size_t size, HufTable* t, Err* err) {
  if (size < 1) return err->corrupt("missing Huffman tree description"), 0;
  uint8_t w[256];
  unsigned n = 0;
  size_t used;
  const unsigned hb = src[0];
  if (hb >= 128) {  // direct representation, 4 bits per weight
    n = hb - 127;
    used = 1 + (n + 1) / 2;
    if (used > size) return err->corrupt("Huffman weights overrun the literals"), 0;
    for (unsigned i = 0; i < n; ++i) w[i] = (i & 1) ? src[1 + i / 2] & 15 : src[1 + i / 2] >> 4;
  } else {
    used = 1 + hb;
    if (hb == 0 || used > size) return err->corrupt("bad Huffman weights size"), 0;
    if (!read_fse_weights(src + 1, hb, w, &n, err)) return 0;
  }
  uint32_t total = 0;
  for (unsigned i = 0; i < n; ++i) {
    if (w[i] > kMaxHufBits) return err->corrupt("Huffman weight too large"), 0;
    if (w[i]) total += 1u << (w[i] - 1);
  }
  if (total == 0) return err->corrupt("Huffman weights all zero"), 0;
  const unsigned max_bits = highbit(total) + 1;
  const uint32_t rest = (1u << max_bits) - total;
  if (max_bits > kMaxHufBits || (rest & (rest - 1)) != 0)
    return err->corrupt("Huffman weights do not form a prefix code"), 0;
  w[n++] = uint8_t(highbit(rest) + 1);  // implied last weight
  // Codes are assigned by increasing weight, then symbol: weight w owns 2^(w-1) table cells.
  uint32_t start[kMaxHufBits + 2] = {};
  for (unsigned i = 0; i < n; ++i)
    if (w[i]) start[w[i]] += 1u << (w[i] - 1);
  uint32_t acc = 0;
  for (unsigned k = 1; k <= kMaxHufBits + 1; ++k) {
    const uint32_t c = start[k];
    start[k] = acc;
    acc += c;
  }
  for (unsigned s = 0; s < n; ++s) {
    if (!w[s]) continue;
    const uint16_t entry = uint16_t(s | (max_bits + 1 - w[s]) << 8);
    const uint32_t len = 1u << (w[s] - 1);
    for (uint32_t j = 0; j < len; ++j) t->e[start[w[s]] + j] = entry;
    start[w[s]] += len;
  }
  t->max_bits = max_bits;
  return used;
}

namespace {

using State = BitReader::State;

// One symbol; needs s.used + mb <= 64 (mb >= 1).
inline uint8_t decode_symbol(const uint16_t* t, unsigned mb, State& s) {
  const uint16_t e = t[(s.bits << s.used) >> (64 - mb)];
  s.used += e >> 8;
  return uint8_t(e);
}

// Decodes dst[0..n) from one stream; 4 symbols of <= 11 bits per reload.
void decode_stream(const uint16_t* t, unsigned mb, BitReader& br, State& s, uint8_t* d,
                   uint8_t* e) {
  for (; e - d >= 4; d += 4) {
    br.reload(s);
    d[0] = decode_symbol(t, mb, s);
    d[1] = decode_symbol(t, mb, s);
    d[2] = decode_symbol(t, mb, s);
    d[3] = decode_symbol(t, mb, s);
  }
  for (; d < e; ++d) {
    br.reload(s);
    *d = decode_symbol(t, mb, s);
  }
}

}  // namespace

bool decode_huffman(const HufTable& t, bool four_streams, const uint8_t* src, size_t size,
                    uint8_t* dst, size_t n, Err* err) {
  const unsigned mb = t.max_bits;
  if (!four_streams) {
    BitReader br;
    if (!br.init(src, size)) return err->corrupt("bad Huffman stream");
    State s = br.state();
    decode_stream(t.e, mb, br, s, dst, dst + n);
    br.state() = s;
    if (br.remaining() != 0) return err->corrupt("Huffman stream not fully consumed");
    return true;
  }
  // Jump table: three 2-byte stream sizes; each stream but the last regenerates ceil(n/4).
  if (size < 6) return err->corrupt("Huffman jump table truncated");
  size_t len[4], total = 6;
  for (int i = 0; i < 3; ++i) total += len[i] = size_t(src[2 * i]) | size_t(src[2 * i + 1]) << 8;
  if (total > size) return err->corrupt("Huffman jump table overruns the literals");
  len[3] = size - total;
  const size_t seg = (n + 3) / 4;
  if (3 * seg > n) return err->corrupt("too few literals for 4 streams");
  BitReader br[4];
  const uint8_t* p = src + 6;
  for (int i = 0; i < 4; ++i) {
    if (!br[i].init(p, len[i])) return err->corrupt("bad Huffman stream");
    p += len[i];
  }
  // Interleaved main loop over the 4 streams (independent dependency chains), state in locals;
  // 5 symbols of <= 11 bits fit the 57 bits guaranteed after a reload.
  State s0 = br[0].state(), s1 = br[1].state(), s2 = br[2].state(), s3 = br[3].state();
  uint8_t *d0 = dst, *d1 = dst + seg, *d2 = dst + 2 * seg, *d3 = dst + 3 * seg;
  uint8_t* const e3 = dst + n;
  for (; e3 - d3 >= 5; d0 += 5, d1 += 5, d2 += 5, d3 += 5) {
    br[0].reload(s0);
    br[1].reload(s1);
    br[2].reload(s2);
    br[3].reload(s3);
    for (int k = 0; k < 5; ++k) {
      d0[k] = decode_symbol(t.e, mb, s0);
      d1[k] = decode_symbol(t.e, mb, s1);
      d2[k] = decode_symbol(t.e, mb, s2);
      d3[k] = decode_symbol(t.e, mb, s3);
    }
  }
  decode_stream(t.e, mb, br[0], s0, d0, dst + seg);
  decode_stream(t.e, mb, br[1], s1, d1, dst + 2 * seg);
  decode_stream(t.e, mb, br[2], s2, d2, dst + 3 * seg);
  decode_stream(t.e, mb, br[3], s3, d3, e3);
  br[0].state() = s0;
  br[1].state() = s1;
  br[2].state() = s2;
  br[3].state() = s3;
  for (int i = 0; i < 4; ++i)
    if (br[i].remaining() != 0) return err->corrupt("Huffman stream not fully consumed");
  return true;
}

}  // namespace giv::dec::zstd
