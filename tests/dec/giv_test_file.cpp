// Test helpers; see giv_test_file.h.
#include "giv_test_file.h"

#include <cstring>

#include "bytes.h"
#include "crc32c.h"

namespace giv::test {

fmt::Layout simple_layout(uint32_t id, const std::vector<uint16_t>& grids) {
  fmt::Layout l;
  l.id = id;
  l.genus = 0;
  l.node_count = 2;
  l.paths = {{0, 1}};
  for (uint16_t n : grids) {
    fmt::TierLayout t;
    t.grid_size = n;
    const uint32_t half = 2 * (uint32_t(n) - 1);
    t.segments = {{0, half, 0, false}, {half, half, 0, true}};
    l.tiers.push_back(t);
  }
  return l;
}

uint32_t hash32(const uint8_t* data, size_t size) {
  return dec::crc32c(data, size);
}

#ifdef GIV_HAVE_WRITER
fmt::SequenceHeader make_sequence(const FileOptions& o) {
  fmt::SequenceHeader seq;
  seq.fps_num = 30000;
  seq.fps_den = 1001;
  uint32_t total = 0;
  for (uint32_t f : o.segment_frames) total += f;
  seq.frame_count = o.known_count ? total : fmt::kUnknownCount;
  for (uint16_t n : o.grids) {
    fmt::TierInfo t;
    t.grid_size = n;
    t.bit_depth = o.bit_depth;
    seq.tiers.push_back(t);
  }
  return seq;
}

std::vector<writer::SegmentData> make_segments(const FileOptions& o) {
  std::vector<writer::SegmentData> segs;
  uint32_t first = 0;
  for (size_t s = 0; s < o.segment_frames.size(); ++s) {
    writer::SegmentData d;
    const uint32_t n = o.segment_frames[s];
    d.header.frame_count = n;
    d.header.layout_id = o.distinct_layouts ? uint32_t(100 + s) : 7;
    d.layout = simple_layout(d.header.layout_id, o.grids);
    for (uint32_t i = 0; i < n; ++i) {
      fmt::FrameRecord r;
      r.layout_id = d.header.layout_id;
      r.origin[0] = -1.0f - float(first + i);
      r.origin[1] = 0.5f;
      r.origin[2] = 2.0f;
      r.extent = 3.0f + float(i);
      d.records.push_back(r);
    }
    d.access_units.resize(o.grids.size());
    d.idr.resize(o.grids.size());
    for (size_t t = 0; t < o.grids.size(); ++t) {
      for (uint32_t i = 0; i < n; ++i) {
        // Fake Annex B bytes whose length and content depend on (segment, tier, frame).
        std::vector<uint8_t> au = {0, 0, 0, 1, uint8_t(i == 0 ? 0x65 : 0x41)};
        for (uint32_t k = 0; k < 3 + (first + i) % 5 + t; ++k)
          au.push_back(uint8_t(s * 31 + t * 7 + i * 3 + k));
        d.access_units[t].push_back(au);
        d.idr[t].push_back(i == 0 ? 1 : 0);
      }
    }
    first += n;
    segs.push_back(std::move(d));
  }
  return segs;
}

std::vector<uint8_t> make_file(const FileOptions& o) {
  std::vector<uint8_t> out;
  writer::ContainerWriter w(writer::vector_sink(&out),
                            o.patch ? writer::vector_patch(&out) : nullptr, 3);
  if (!w.begin(make_sequence(o))) return {};
  for (const auto& s : make_segments(o))
    if (!w.write_segment(s)) return {};
  if (!w.finish(o.index)) return {};
  return out;
}

std::vector<uint8_t> chunk_bytes(uint32_t tag, const std::vector<uint8_t>& payload) {
  return writer::ContainerWriter::make_chunk(tag, payload.data(), payload.size());
}
#else
std::vector<uint8_t> make_file(const FileOptions&) {
  return {};
}

std::vector<uint8_t> chunk_bytes(uint32_t tag, const std::vector<uint8_t>& payload) {
  std::vector<uint8_t> c(8);
  for (int i = 0; i < 4; ++i) c[i] = uint8_t(tag >> (8 * i));
  for (int i = 0; i < 4; ++i) c[4 + i] = uint8_t(payload.size() >> (8 * i));
  c.insert(c.end(), payload.begin(), payload.end());
  uint32_t crc =
      dec::crc32c_update(dec::crc32c_update(0, c.data(), 4), payload.data(), payload.size());
  for (int i = 0; i < 4; ++i) c.push_back(uint8_t(crc >> (8 * i)));
  return c;
}
#endif

std::vector<RawChunk> split_chunks(const std::vector<uint8_t>& file) {
  std::vector<RawChunk> out;
  size_t pos = fmt::kFileHeaderSize;
  while (pos + fmt::kChunkOverhead <= file.size()) {
    RawChunk c;
    c.tag = dec::load_u32(&file[pos]);
    const uint32_t size = dec::load_u32(&file[pos + 4]);
    c.offset = pos;
    if (pos + fmt::kChunkOverhead + size > file.size()) break;
    c.payload.assign(file.begin() + long(pos + 8), file.begin() + long(pos + 8 + size));
    out.push_back(std::move(c));
    pos += fmt::kChunkOverhead + size;
  }
  return out;
}

std::vector<uint8_t> join_chunks(const std::vector<uint8_t>& file_header,
                                 const std::vector<RawChunk>& chunks) {
  std::vector<uint8_t> out(file_header.begin(), file_header.begin() + fmt::kFileHeaderSize);
  for (const RawChunk& c : chunks) {
    const std::vector<uint8_t> b = chunk_bytes(c.tag, c.payload);
    out.insert(out.end(), b.begin(), b.end());
  }
  return out;
}

int find_chunk(const std::vector<RawChunk>& chunks, uint32_t tag, int occurrence) {
  for (size_t i = 0; i < chunks.size(); ++i)
    if (chunks[i].tag == tag && occurrence-- == 0) return int(i);
  return -1;
}

namespace {

// Drains access units; returns false once decoding has finished (status recorded in r).
bool drain(giv_decoder* dec, DecodeResult* r) {
  for (;;) {
    giv_access_unit au;
    const giv_status st = giv_decoder_next_access_unit(dec, &au);
    if (st == GIV_ERR_NEED_MORE_DATA) return true;
    if (st != GIV_OK) {
      r->final_status = st;
      if (st != GIV_END_OF_STREAM) r->message = giv_decoder_last_error(dec);
      return false;
    }
    char line[128];
    std::snprintf(line, sizeof line, "t%u f%u s%u idr%u n%zu h%08x @%llu\n", au.tier, au.frame,
                  au.segment, au.is_idr, au.size, unsigned(hash32(au.data, au.size)),
                  (unsigned long long)au.offset);
    r->log += line;
  }
}

}  // namespace

DecodeResult decode(const std::vector<uint8_t>& data, const std::vector<size_t>& cuts,
                    const DecodeOptions& o) {
  DecodeResult r;
  giv_decoder* dec = nullptr;
  giv_status st = giv_decoder_create(o.settings, &dec);
  if (st != GIV_OK) {
    r.final_status = st;
    return r;
  }
  bool tier_selected = o.tier < 0;
  size_t start = 0;
  bool running = true;
  for (size_t i = 0; i <= cuts.size() && running; ++i) {
    const size_t end = i < cuts.size() ? cuts[i] : data.size();
    if (end < start) continue;
    const uint8_t* p = data.data() + start;
    size_t left = end - start;
    start = end;
    do {
      size_t consumed = left;
      st = giv_decoder_push(dec, p, left, o.bounded ? &consumed : nullptr);
      if (st != GIV_OK) {
        r.final_status = st;
        r.message = giv_decoder_last_error(dec);
        running = false;
        break;
      }
      p += consumed;
      left -= consumed;
      if (!tier_selected) {
        giv_sequence_info info;
        if (giv_decoder_get_info(dec, &info) == GIV_OK) {
          tier_selected = true;
          if (giv_decoder_select_tier(dec, uint32_t(o.tier)) != GIV_OK) r.log += "select failed\n";
        }
      }
      running = drain(dec, &r);
    } while (left > 0 && running);
  }
  if (running) {
    if (o.end_of_input && giv_decoder_end_of_input(dec) != GIV_OK) r.log += "end failed\n";
    if (drain(dec, &r)) r.final_status = GIV_ERR_NEED_MORE_DATA;
  }
  giv_decoder_destroy(&dec);
  return r;
}

}  // namespace giv::test
