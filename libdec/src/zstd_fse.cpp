// zstd FSE: table descriptions (RFC 8878 4.1.1), decoding tables, and the sequence code tables
// (3.1.1.3.2.1).
#include "zstd_internal.h"

namespace giv::dec::zstd {
namespace {

// Little-endian forward bit reader for table descriptions; bytes past the end read as zero, the
// caller checks the final position.
struct ForwardBits {
  const uint8_t* p;
  size_t size;
  size_t pos = 0;  // in bits
  uint32_t peek(unsigned n) const {
    uint32_t v = 0;
    const size_t byte = pos >> 3;
    if (byte + 4 <= size) {
      v = load32(p + byte);
    } else {
      for (unsigned i = 0; byte + i < size && i < 4; ++i) v |= uint32_t(p[byte + i]) << (8 * i);
    }
    return (v >> (pos & 7)) & ((1u << n) - 1);
  }
  uint32_t read(unsigned n) {
    uint32_t v = peek(n);
    pos += n;
    return v;
  }
};

// 3.1.1.3.2.2 Default distributions.
constexpr int16_t kLLDefault[36] = {4, 3, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 1, 1, 1, 2, 2,
                                    2, 2, 2, 2, 2, 2, 2, 3, 2, 1, 1, 1, 1, 1, -1, -1, -1, -1};
constexpr int16_t kMLDefault[53] = {1, 4, 3, 2, 2, 2, 2, 2, 2, 1, 1, 1, 1, 1, 1, 1, 1, 1,
                                    1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1,
                                    1, 1, 1, 1, 1, 1, 1, 1, 1, 1, -1, -1, -1, -1, -1, -1, -1};
constexpr int16_t kOFDefault[29] = {1, 1, 1, 1, 1, 1, 2, 2, 2, 1, 1, 1, 1, 1, 1,
                                    1, 1, 1, 1, 1, 1, 1, 1, 1, -1, -1, -1, -1, -1};

// 3.1.1.3.2.1.1 Literals_Length and Match_Length codes: baseline and number of extra bits.
constexpr uint32_t kLLBase[36] = {0,  1,  2,   3,   4,   5,    6,    7,    8,    9,     10,    11,
                                  12, 13, 14,  15,  16,  18,   20,   22,   24,   28,    32,    40,
                                  48, 64, 128, 256, 512, 1024, 2048, 4096, 8192, 16384, 32768, 65536};
constexpr uint8_t kLLBits[36] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,  0,  0,  0,  1,  1,
                                 1, 1, 2, 2, 3, 3, 4, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};
constexpr uint32_t kMLBase[53] = {
    3,  4,  5,  6,  7,  8,  9,  10, 11,  12,  13,  14,  15,   16,   17,   18,   19,    20,
    21, 22, 23, 24, 25, 26, 27, 28, 29,  30,  31,  32,  33,   34,   35,   37,   39,    41,
    43, 47, 51, 59, 67, 83, 99, 131, 259, 515, 1027, 2051, 4099, 8195, 16387, 32771, 65539};
constexpr uint8_t kMLBits[53] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,  0,
                                 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1,  1,
                                 2, 2, 3, 3, 4, 4, 5, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};

constexpr unsigned kMaxSym[3] = {35, 31, 52};  // LL, OF, ML
constexpr unsigned kMaxLog[3] = {9, 8, 9};

SeqEntry map_symbol(SeqKind kind, unsigned sym, uint16_t base, uint8_t nb) {
  switch (kind) {
    case kLiteralLength: return {kLLBase[sym], base, nb, kLLBits[sym]};
    case kMatchLength: return {kMLBase[sym], base, nb, kMLBits[sym]};
    default: return {uint32_t(1) << sym, base, nb, uint8_t(sym)};  // Offset_Value = 2^N + N bits
  }
}

// 4.1.1 FSE table construction; make(sym, base, nb) forms the entries, so sequence tables get
// their baselines in the same pass.
template <class Entry, class Make>
bool build_table(const int16_t* counts, unsigned nsym, unsigned log, Entry* table, Make make,
                 Err* err) {
  const int size = 1 << log;
  int high = size - 1;
  uint16_t next[256];
  uint8_t sym[1u << kMaxFseLog];
  for (unsigned s = 0; s < nsym; ++s) {
    if (counts[s] == -1) {  // "less than 1" symbols take the last cells, full-width states
      if (high < 0) return err->corrupt("FSE table overfull");
      sym[high--] = uint8_t(s);
      next[s] = 1;
    } else {
      next[s] = uint16_t(counts[s]);
    }
  }
  // Spread the other symbols with the fixed step; it visits every cell since it is odd. The
  // symbols are first listed in order with 8-byte stores (no per-symbol loop mispredictions).
  uint8_t list[(1u << kMaxFseLog) + 8];
  int k = 0;
  for (unsigned s = 0; s < nsym; ++s) {
    const uint64_t v = 0x0101010101010101ull * s;
    for (int i = 0; i < counts[s]; i += 8) std::memcpy(list + k + i, &v, 8);
    k += counts[s] > 0 ? counts[s] : 0;
  }
  const int step = (size >> 1) + (size >> 3) + 3, mask = size - 1;
  int pos = 0;
  for (int i = 0; i < k; ++i) {
    sym[pos] = list[i];
    do pos = (pos + step) & mask;
    while (pos > high);
  }
  if (pos != 0) return err->corrupt("FSE counts do not fill the table");
  for (int u = 0; u < size; ++u) {
    const unsigned x = next[sym[u]]++;
    const unsigned nb = log - highbit(x);
    table[u] = make(sym[u], uint16_t((x << nb) - unsigned(size)), uint8_t(nb));
  }
  return true;
}

bool build_seq_table(SeqKind kind, const int16_t* counts, unsigned nsym, unsigned log,
                     SeqTable* t, Err* err) {
  SeqEntry code[53];  // per symbol: baseline and extra bits
  for (unsigned s = 0; s < nsym; ++s) code[s] = map_symbol(kind, s, 0, 0);
  t->log = log;
  return build_table(
      counts, nsym, log, t->e,
      [&code](unsigned s, uint16_t base, uint8_t nb) {
        return SeqEntry{code[s].value, base, nb, code[s].extra};
      },
      err);
}

}  // namespace

size_t read_fse_counts(const uint8_t* src, size_t size, unsigned max_log, unsigned max_sym,
                       int16_t* counts, unsigned* nsym, unsigned* log, Err* err) {
  if (size == 0) return err->corrupt("empty FSE table description"), 0;
  ForwardBits br{src, size};
  const unsigned al = br.read(4) + 5;
  if (al > max_log) return err->corrupt("FSE accuracy log too large"), 0;
  int remaining = (1 << al) + 1, threshold = 1 << al;
  unsigned nbits = al + 1, s = 0;
  while (remaining > 1) {
    if (s > max_sym) return err->corrupt("FSE table has too many symbols"), 0;
    const int max = 2 * threshold - 1 - remaining;
    const int v = int(br.peek(nbits));
    int value;
    if ((v & (threshold - 1)) < max) {
      value = v & (threshold - 1);
      br.pos += nbits - 1;
    } else {
      value = v & (2 * threshold - 1);
      if (value >= threshold) value -= max;
      br.pos += nbits;
    }
    const int count = value - 1;
    remaining -= count < 0 ? -count : count;
    counts[s++] = int16_t(count);
    if (count == 0) {  // 2-bit repeat flags of further zero counts
      for (;;) {
        const unsigned rep = br.read(2);
        for (unsigned i = 0; i < rep; ++i) {
          if (s > max_sym) return err->corrupt("FSE zero run past the last symbol"), 0;
          counts[s++] = 0;
        }
        if (rep != 3) break;
      }
    }
    if (remaining < 1) return err->corrupt("FSE counts exceed the table"), 0;
    while (remaining < threshold) {
      --nbits;
      threshold >>= 1;
    }
    if (br.pos > 8 * size) return err->corrupt("FSE table description overruns its block"), 0;
  }
  if (remaining != 1 || br.pos > 8 * size) return err->corrupt("bad FSE table description"), 0;
  *nsym = s;
  *log = al;
  return (br.pos + 7) >> 3;
}

bool build_fse_table(const int16_t* counts, unsigned nsym, unsigned log, FseEntry* table,
                     Err* err) {
  return build_table(
      counts, nsym, log, table,
      [](unsigned s, uint16_t base, uint8_t nb) { return FseEntry{base, nb, uint8_t(s)}; }, err);
}

size_t read_seq_table(SeqKind kind, unsigned mode, const uint8_t* src, size_t size, SeqTable* t,
                      Err* err) {
  if (mode == 1) {  // RLE: one symbol, zero-bit state
    if (size < 1) return err->corrupt("missing RLE sequence symbol"), SIZE_MAX;
    if (src[0] > kMaxSym[kind]) return err->corrupt("RLE sequence symbol out of range"), SIZE_MAX;
    t->log = 0;
    t->e[0] = map_symbol(kind, src[0], 0, 0);
    return 1;
  }
  if (mode == 0) {  // predefined: built once (thread-safe static initialization)
    static const auto kTables = [] {
      struct Tables {
        SeqTable t[3];
      } r;
      const int16_t* c[3] = {kLLDefault, kOFDefault, kMLDefault};
      const unsigned nsym[3] = {36, 29, 53}, log[3] = {6, 5, 6};
      Err unused;
      for (int k = 0; k < 3; ++k)
        build_seq_table(SeqKind(k), c[k], nsym[k], log[k], &r.t[k], &unused);
      return r;
    }();
    const SeqTable& p = kTables.t[kind];
    std::memcpy(t->e, p.e, sizeof(SeqEntry) << p.log);
    t->log = p.log;
    return 0;
  }
  int16_t counts[64];
  unsigned nsym = 0, log = 0;
  const size_t used =
      read_fse_counts(src, size, kMaxLog[kind], kMaxSym[kind], counts, &nsym, &log, err);
  if (used == 0 || !build_seq_table(kind, counts, nsym, log, t, err)) return SIZE_MAX;
  return used;
}

}  // namespace giv::dec::zstd
