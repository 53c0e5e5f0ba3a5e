// Fuzz target (1): the container parser fed in random-sized pieces must give exactly what one-shot
// parsing gives. Input: split seed u32 | mode u8 | file bytes.
// One-shot: push everything, end_of_input, then next_access_unit until it stops. Split: push
// pieces of pseudo-random sizes (1 byte to 64 KiB), with unbounded pushes or bounded ones
// (consumed != NULL, at most one chunk buffered), calling next_access_unit whenever the decoder
// has what it needs. Both must produce the same sequence of access units (frame, segment, offset,
// tier, IDR flag, bytes) and the same final status, and the same sequence information.
#include <string>
#include <vector>

#include "api_util.h"

namespace {

constexpr size_t kMaxUnits = 256;

struct Event {
  giv_status status;
  uint32_t frame = 0, segment = 0;
  uint64_t offset = 0, hash = 0;
  size_t size = 0;
  uint8_t tier = 0, idr = 0;
  bool operator==(const Event& o) const {
    return status == o.status && frame == o.frame && segment == o.segment && offset == o.offset &&
           hash == o.hash && size == o.size && tier == o.tier && idr == o.idr;
  }
};

struct Trace {
  std::vector<Event> events;  // access units, then the final status
  giv_status info_status = GIV_ERR_NEED_MORE_DATA;
  giv_sequence_info info;
  bool done = false;
};

// Calls next_access_unit until NEED_MORE_DATA (returns false) or a final status (true).
bool pull(giv_decoder* dec, Trace* t) {
  while (!t->done) {
    giv_access_unit au;
    const giv_status st = giv_decoder_next_access_unit(dec, &au);
    FUZZ_CHECK_STATUS(st, dec);
    if (st == GIV_ERR_NEED_MORE_DATA) return false;
    Event e;
    e.status = st;
    if (st == GIV_OK) {
      e.frame = au.frame;
      e.segment = au.segment;
      e.offset = au.offset;
      e.size = au.size;
      e.tier = au.tier;
      e.idr = au.is_idr;
      e.hash = giv::fuzz::hash64(au.data, au.size);
    }
    t->events.push_back(e);
    if (st != GIV_OK || t->events.size() >= kMaxUnits) t->done = true;
  }
  return true;
}

void finish(giv_decoder* dec, Trace* t) {
  const giv_status st = giv_decoder_end_of_input(dec);
  FUZZ_CHECK_STATUS(st, dec);
  const bool complete = pull(dec, t);
  FUZZ_CHECK(complete, "NEED_MORE_DATA after end_of_input: %s", giv_decoder_last_error(dec));
  std::memset(&t->info, 0, sizeof t->info);
  t->info_status = giv_decoder_get_info(dec, &t->info);
}

Trace one_shot(const giv_settings& s, const uint8_t* data, size_t size) {
  Trace t;
  giv_decoder* dec = nullptr;
  FUZZ_CHECK(giv_decoder_create(&s, &dec) == GIV_OK, "create");
  const giv_status st = giv_decoder_push(dec, data, size, nullptr);
  FUZZ_CHECK_STATUS(st, dec);
  finish(dec, &t);
  giv_decoder_destroy(&dec);
  return t;
}

Trace split(const giv_settings& s, const uint8_t* data, size_t size, uint32_t seed,
            bool bounded) {
  Trace t;
  giv::fuzz::Rng rng(seed);
  giv_decoder* dec = nullptr;
  FUZZ_CHECK(giv_decoder_create(&s, &dec) == GIV_OK, "create");
  size_t off = 0;
  int stalls = 0;
  while (off < size && !t.done) {
    const uint32_t kind = rng.below(4);
    size_t want = kind == 0 ? 1 : kind == 1 ? 1 + rng.below(16) : 1 + rng.below(kind == 2 ? 512 : 65536);
    if (want > size - off) want = size - off;
    size_t consumed = 0;
    const giv_status st = giv_decoder_push(dec, data + off, want, bounded ? &consumed : nullptr);
    FUZZ_CHECK_STATUS(st, dec);
    if (st != GIV_OK) break;  // sticky: the pulls below report it
    if (!bounded) consumed = want;
    FUZZ_CHECK(consumed <= want, "consumed %zu of %zu", consumed, want);
    off += consumed;
    pull(dec, &t);
    // A bounded push takes nothing only when a complete chunk waits to be pulled.
    stalls = consumed == 0 ? stalls + 1 : 0;
    FUZZ_CHECK(stalls < 3, "bounded push makes no progress at offset %zu: %s", off,
               giv_decoder_last_error(dec));
  }
  finish(dec, &t);
  giv_decoder_destroy(&dec);
  return t;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  giv::fuzz::Params p(data, size);
  const uint32_t seed = p.u32();
  const uint8_t mode = p.u8();
  const giv_settings s = giv::fuzz::fuzz_settings((mode & 7) == 0);
  const Trace a = one_shot(s, p.rest(), p.remaining());
  const Trace b = split(s, p.rest(), p.remaining(), seed, mode & 8);
  FUZZ_CHECK(a.events.size() == b.events.size(), "%zu events one-shot, %zu split",
             a.events.size(), b.events.size());
  for (size_t i = 0; i < a.events.size(); ++i)
    FUZZ_CHECK(a.events[i] == b.events[i], "event %zu differs: status %d/%d frame %u/%u", i,
               int(a.events[i].status), int(b.events[i].status), a.events[i].frame,
               b.events[i].frame);
  FUZZ_CHECK(a.info_status == b.info_status, "get_info %d vs %d", int(a.info_status),
             int(b.info_status));
  if (a.info_status == GIV_OK)
    FUZZ_CHECK(a.info.frame_count == b.info.frame_count && a.info.tier_count == b.info.tier_count &&
                   a.info.known_segment_count == b.info.known_segment_count &&
                   a.info.index_loaded == b.info.index_loaded,
               "sequence info differs");
  return 0;
}
