// Container writer; byte layouts from libdec/src/format.h (normative text: spec/).
#include "container_writer.hpp"

#include <zstd.h>

#include <algorithm>
#include <cstring>

#include "crc32c.h"

namespace giv::writer {
namespace {

void put_u8(std::vector<uint8_t>* b, uint8_t v) {
  b->push_back(v);
}
void put_u16(std::vector<uint8_t>* b, uint16_t v) {
  b->push_back(uint8_t(v));
  b->push_back(uint8_t(v >> 8));
}
void put_u32(std::vector<uint8_t>* b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b->push_back(uint8_t(v >> (8 * i)));
}
void put_u64(std::vector<uint8_t>* b, uint64_t v) {
  put_u32(b, uint32_t(v));
  put_u32(b, uint32_t(v >> 32));
}
void put_f32(std::vector<uint8_t>* b, float f) {
  uint32_t v;
  std::memcpy(&v, &f, 4);
  put_u32(b, v);
}

}  // namespace

ContainerWriter::ContainerWriter(Sink sink, Patch patch, int zstd_level)
    : sink_(std::move(sink)), patch_(std::move(patch)), level_(zstd_level) {}

bool ContainerWriter::fail(std::string message) {
  if (!failed_) error_ = std::move(message);
  failed_ = true;
  return false;
}

bool ContainerWriter::emit(const std::vector<uint8_t>& bytes) {
  if (!sink_ || !sink_(bytes.data(), bytes.size())) return fail("sink write failed");
  offset_ += bytes.size();
  return true;
}

std::vector<uint8_t> ContainerWriter::make_chunk(uint32_t tag, const uint8_t* payload,
                                                 size_t size) {
  std::vector<uint8_t> c;
  c.reserve(fmt::kChunkOverhead + size);
  put_u32(&c, tag);
  put_u32(&c, uint32_t(size));
  c.insert(c.end(), payload, payload + size);
  uint32_t crc = dec::crc32c_update(0, c.data(), 4);
  crc = dec::crc32c_update(crc, payload, size);
  put_u32(&c, crc);
  return c;
}

bool ContainerWriter::emit_chunk(uint32_t tag, const std::vector<uint8_t>& payload,
                                 uint64_t* counter) {
  if (payload.size() > fmt::kMaxChunkSize) return fail("chunk payload exceeds 256 MiB");
  const std::vector<uint8_t> c = make_chunk(tag, payload.data(), payload.size());
  if (counter) *counter += c.size();
  return emit(c);
}

bool ContainerWriter::compress(const std::vector<uint8_t>& raw, std::vector<uint8_t>* out) {
  out->resize(ZSTD_compressBound(raw.size()));
  const size_t n = ZSTD_compress(out->data(), out->size(), raw.data(), raw.size(), level_);
  if (ZSTD_isError(n)) return fail(std::string("zstd: ") + ZSTD_getErrorName(n));
  out->resize(n);
  return true;
}

std::vector<uint8_t> ContainerWriter::serialize_sequence_header(const fmt::SequenceHeader& seq) {
  std::vector<uint8_t> p;
  put_u32(&p, seq.fps_num);
  put_u32(&p, seq.fps_den);
  put_u32(&p, seq.frame_count);
  put_u8(&p, uint8_t(seq.tiers.size()));
  put_u8(&p, seq.quant_mode);
  put_u16(&p, 0);
  for (const fmt::TierInfo& t : seq.tiers) {
    put_u16(&p, t.grid_size);
    put_u8(&p, t.bit_depth);
    put_u8(&p, t.profile_idc);
    put_u8(&p, t.chroma_format);
    put_u8(&p, t.picture_layout);
    put_u16(&p, 0);
  }
  return p;
}

std::vector<uint8_t> ContainerWriter::serialize_layout(const fmt::Layout& l) {
  std::vector<uint8_t> b;
  put_u8(&b, l.genus);
  put_u8(&b, 0);
  put_u16(&b, l.node_count);
  put_u16(&b, uint16_t(l.paths.size()));
  put_u8(&b, uint8_t(l.tiers.size()));
  put_u8(&b, 0);
  for (const fmt::LayoutPath& p : l.paths) {
    put_u16(&b, p.start_node);
    put_u16(&b, p.end_node);
  }
  for (const fmt::TierLayout& t : l.tiers) {
    put_u16(&b, t.grid_size);
    put_u16(&b, uint16_t(t.segments.size()));
    for (const fmt::LayoutSegment& s : t.segments) {
      put_u32(&b, s.start);
      put_u32(&b, s.length);
      put_u16(&b, s.path);
      put_u8(&b, s.reversed ? fmt::kLayoutSegmentReversed : 0);
      put_u8(&b, 0);
    }
  }
  return b;
}

std::vector<uint8_t> ContainerWriter::serialize_records(
    const std::vector<fmt::FrameRecord>& records) {
  std::vector<uint8_t> b;
  b.reserve(records.size() * fmt::kFrameRecordSize);
  for (const fmt::FrameRecord& r : records) {
    put_u32(&b, r.layout_id);
    put_u32(&b, r.flags);
    for (float o : r.origin) put_f32(&b, o);
    put_f32(&b, r.extent);
  }
  return b;
}

bool ContainerWriter::begin(const fmt::SequenceHeader& seq) {
  if (begun_) return fail("begin called twice");
  if (seq.tiers.empty() || seq.tiers.size() > fmt::kMaxTiers) return fail("tier count not 1..8");
  for (const fmt::TierInfo& t : seq.tiers)
    if (t.grid_size < fmt::kMinGridSize || t.grid_size > fmt::kMaxGridSize)
      return fail("tier grid_size outside [3, 4096]");
  begun_ = true;
  seq_ = seq;
  tier_bytes_.assign(seq.tiers.size(), 0);
  index_ = fmt::Index();
  index_.tier_count = uint8_t(seq.tiers.size());
  std::vector<uint8_t> header(fmt::kMagic, fmt::kMagic + 4);
  put_u8(&header, fmt::kVersionMajor);
  // The lowest minor version that defines what the file uses: luma tiles need 1.1.
  uint8_t minor = fmt::kVersionMinor;
  for (const fmt::TierInfo& t : seq.tiers)
    if (t.picture_layout == fmt::kPictureLayoutLumaTiles)
      minor = std::max(minor, fmt::kMinorLumaTiles);
  put_u8(&header, minor);
  put_u16(&header, 0);
  metadata_bytes_ += header.size();
  if (!emit(header)) return false;
  seqh_offset_ = offset_;
  return emit_chunk(fmt::kTagSequenceHeader, serialize_sequence_header(seq), &metadata_bytes_);
}

bool ContainerWriter::write_segment(const SegmentData& seg) {
  if (failed_) return false;
  if (!begun_ || finished_) return fail("write_segment outside begin/finish");
  const size_t tiers = seq_.tiers.size();
  const uint32_t n = uint32_t(seg.records.size());
  if (n == 0 || seg.header.frame_count != n)
    return fail("segment frame_count does not match its records");
  if (uint64_t(frames_) + n >= fmt::kUnknownCount) return fail("too many frames");
  if (seq_.frame_count != fmt::kUnknownCount && uint64_t(frames_) + n > seq_.frame_count)
    return fail("more frames than SEQH frame_count");
  if (seg.layout.id != seg.header.layout_id) return fail("layout.id != header.layout_id");
  if (seg.layout.tiers.size() != tiers) return fail("layout tier count != SEQH tier count");
  if (seg.access_units.size() != tiers || seg.idr.size() != tiers)
    return fail("access_units / idr need one list per tier");
  if (!seg.frame_of_au.empty() && seg.frame_of_au.size() != tiers)
    return fail("frame_of_au needs one list per tier");
  for (size_t t = 0; t < tiers; ++t) {
    if (seg.access_units[t].size() != n || seg.idr[t].size() != n)
      return fail("tier " + std::to_string(t) + ": access unit count != frame_count");
    if (!seg.idr[t][0]) return fail("tier " + std::to_string(t) + ": first access unit not IDR");
    if (!seg.frame_of_au.empty()) {
      if (seg.frame_of_au[t].size() != n) return fail("frame_of_au size != frame_count");
      std::vector<uint8_t> seen(n, 0);
      for (uint32_t f : seg.frame_of_au[t]) {
        if (f >= n || seen[f]) return fail("frame_of_au is not a permutation");
        seen[f] = 1;
      }
    }
    for (const auto& au : seg.access_units[t])
      if (au.empty()) return fail("empty access unit");
  }

  const uint64_t segm_offset = offset_;
  fmt::SegmentHeader h = seg.header;
  h.segment_index = uint32_t(index_.segments.size());
  h.first_frame = frames_;
  std::vector<uint8_t> p;
  put_u32(&p, h.segment_index);
  put_u32(&p, h.first_frame);
  put_u32(&p, h.frame_count);
  put_u32(&p, h.layout_id);
  put_u32(&p, 0);
  if (!emit_chunk(fmt::kTagSegmentHeader, p, &metadata_bytes_)) return false;

  const std::vector<uint8_t> layout_raw = serialize_layout(seg.layout);
  std::vector<uint8_t> z;
  if (!compress(layout_raw, &z)) return false;
  p.clear();
  put_u32(&p, seg.layout.id);
  put_u32(&p, uint32_t(layout_raw.size()));
  p.insert(p.end(), z.begin(), z.end());
  if (!emit_chunk(fmt::kTagLayout, p, &metadata_bytes_)) return false;

  const std::vector<uint8_t> records_raw = serialize_records(seg.records);
  if (!compress(records_raw, &z)) return false;
  p.clear();
  put_u32(&p, uint32_t(records_raw.size()));
  p.insert(p.end(), z.begin(), z.end());
  if (!emit_chunk(fmt::kTagFrameRecords, p, &metadata_bytes_)) return false;

  for (size_t t = 0; t < tiers; ++t) {
    for (uint32_t i = 0; i < n; ++i) {
      const uint64_t rel = offset_ - segm_offset;
      if (rel >= fmt::kIndexIdrBit) return fail("segment larger than 2 GiB");
      const bool idr = seg.idr[t][i] != 0;
      index_.entries.push_back(uint32_t(rel) | (idr ? fmt::kIndexIdrBit : 0));
      const std::vector<uint8_t>& au = seg.access_units[t][i];
      const uint32_t frame = h.first_frame + (seg.frame_of_au.empty() ? i : seg.frame_of_au[t][i]);
      p.clear();
      p.reserve(fmt::kAccessUnitHeaderSize + au.size());
      put_u8(&p, uint8_t(t));
      put_u8(&p, idr ? fmt::kAccessUnitIdr : 0);
      put_u16(&p, 0);
      put_u32(&p, frame);
      p.insert(p.end(), au.begin(), au.end());
      if (!emit_chunk(fmt::kTagAccessUnit, p, &tier_bytes_[t])) return false;
    }
  }
  index_.segments.push_back({segm_offset, h.first_frame, h.frame_count});
  frames_ += n;
  return true;
}

bool ContainerWriter::finish(bool write_index) {
  if (failed_) return false;
  if (!begun_ || finished_) return fail("finish outside begin");
  finished_ = true;
  if (seq_.frame_count != fmt::kUnknownCount && frames_ != seq_.frame_count)
    return fail("wrote " + std::to_string(frames_) + " frames, SEQH says " +
                std::to_string(seq_.frame_count));
  const bool patch_count = seq_.frame_count == fmt::kUnknownCount && patch_ && frames_ > 0;
  if (write_index && !index_.segments.empty()) {
    const uint64_t index_offset = offset_;
    std::vector<uint8_t> p;
    put_u32(&p, uint32_t(index_.segments.size()));
    put_u8(&p, index_.tier_count);
    put_u8(&p, 0);
    put_u16(&p, 0);
    for (const fmt::IndexSegment& s : index_.segments) {
      put_u64(&p, s.offset);
      put_u32(&p, s.first_frame);
      put_u32(&p, s.frame_count);
    }
    for (uint32_t e : index_.entries) put_u32(&p, e);
    if (!emit_chunk(fmt::kTagIndex, p, &metadata_bytes_)) return false;
    p.clear();
    put_u64(&p, index_offset);
    if (!emit_chunk(fmt::kTagTail, p, &metadata_bytes_)) return false;
  }
  if (patch_count) {
    fmt::SequenceHeader s = seq_;
    s.frame_count = frames_;
    const std::vector<uint8_t> payload = serialize_sequence_header(s);
    const std::vector<uint8_t> c =
        make_chunk(fmt::kTagSequenceHeader, payload.data(), payload.size());
    if (!patch_(seqh_offset_, c.data(), c.size())) return fail("patching SEQH frame_count failed");
  }
  return true;
}

bool ContainerWriter::write_file(const std::string& path, const fmt::SequenceHeader& seq,
                                 const std::vector<SegmentData>& segments, std::string* error,
                                 int zstd_level) {
  FileSink file(path);
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (!file.ok()) return fail("cannot open " + path + " for writing");
  ContainerWriter w(file.sink(), file.patch(), zstd_level);
  bool ok = w.begin(seq);
  for (size_t i = 0; ok && i < segments.size(); ++i) ok = w.write_segment(segments[i]);
  ok = ok && w.finish(true);
  if (!ok) return fail(w.error());
  if (!file.close()) return fail("I/O error writing " + path);
  return true;
}

FileSink::FileSink(const std::string& path) : file_(std::fopen(path.c_str(), "wb")), owned_(true) {}
FileSink::FileSink(FILE* file) : file_(file), owned_(false) {}
FileSink::~FileSink() {
  close();
}

ContainerWriter::Sink FileSink::sink() {
  return [this](const uint8_t* d, size_t n) { return file_ && std::fwrite(d, 1, n, file_) == n; };
}

ContainerWriter::Patch FileSink::patch() {
  return [this](uint64_t offset, const uint8_t* d, size_t n) {
    if (!file_) return false;
    const off_t end = ftello(file_);
    if (end < 0 || fseeko(file_, off_t(offset), SEEK_SET) != 0) return false;
    const bool ok = std::fwrite(d, 1, n, file_) == n;
    return fseeko(file_, end, SEEK_SET) == 0 && ok;
  };
}

bool FileSink::close() {
  if (!file_) return true;
  bool ok = std::fflush(file_) == 0 && !std::ferror(file_);
  if (owned_) ok = std::fclose(file_) == 0 && ok;
  file_ = nullptr;
  return ok;
}

ContainerWriter::Sink vector_sink(std::vector<uint8_t>* out) {
  return [out](const uint8_t* d, size_t n) {
    out->insert(out->end(), d, d + n);
    return true;
  };
}

ContainerWriter::Patch vector_patch(std::vector<uint8_t>* out) {
  return [out](uint64_t offset, const uint8_t* d, size_t n) {
    if (offset > out->size() || n > out->size() - offset) return false;
    std::memcpy(out->data() + offset, d, n);
    return true;
  };
}

}  // namespace giv::writer
