// Chunk walker for .giv files (layouts per libdec/src/format.h; normative text in spec/).
#include "giv_file.hpp"

#include <zstd.h>

#include <cstdio>
#include <cstring>

namespace giv::cli {

namespace {

constexpr size_t kMaxRaw = 64u << 20;  // bound on decompressed metadata a tool will hold

uint16_t rd16(const uint8_t* p) {
  return uint16_t(p[0] | p[1] << 8);
}
uint32_t rd32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
uint64_t rd64(const uint8_t* p) {
  return uint64_t(rd32(p)) | uint64_t(rd32(p + 4)) << 32;
}

std::string at(uint32_t tag, uint64_t offset) {
  return tag_name(tag) + " chunk at byte " + std::to_string(offset);
}

// Decompresses a zstd frame of exactly raw_size bytes; false (with *why) otherwise.
bool unzstd(const uint8_t* src, size_t n, uint32_t raw_size, std::vector<uint8_t>* out,
            std::string* why) {
  if (raw_size > kMaxRaw) {
    *why = "raw_size " + std::to_string(raw_size) + " is too large";
    return false;
  }
  out->assign(raw_size, 0);
  const size_t got = ZSTD_decompress(out->data(), out->size(), src, n);
  if (ZSTD_isError(got)) {
    *why = std::string("zstd: ") + ZSTD_getErrorName(got);
    return false;
  }
  if (got != raw_size) {
    *why = "zstd frame holds " + std::to_string(got) + " bytes, raw_size says " +
           std::to_string(raw_size);
    return false;
  }
  return true;
}

bool parse_layout(const std::vector<uint8_t>& raw, fmt::Layout* l, std::string* why) {
  size_t pos = 0;
  auto need = [&](size_t n) {
    if (raw.size() - pos < n) {
      *why = "layout body ends early";
      return false;
    }
    return true;
  };
  if (!need(fmt::kLayoutFixedSize)) return false;
  l->genus = raw[0];
  l->node_count = rd16(&raw[2]);
  const uint16_t paths = rd16(&raw[4]);
  const uint8_t tiers = raw[6];
  pos = 8;
  if (!need(size_t(paths) * 4)) return false;
  l->paths.resize(paths);
  for (auto& p : l->paths) {
    p.start_node = rd16(&raw[pos]);
    p.end_node = rd16(&raw[pos + 2]);
    pos += 4;
  }
  l->tiers.resize(tiers);
  for (auto& t : l->tiers) {
    if (!need(4)) return false;
    t.grid_size = rd16(&raw[pos]);
    const uint16_t n = rd16(&raw[pos + 2]);
    pos += 4;
    if (!need(size_t(n) * 12)) return false;
    t.segments.resize(n);
    for (auto& s : t.segments) {
      s.start = rd32(&raw[pos]);
      s.length = rd32(&raw[pos + 4]);
      s.path = rd16(&raw[pos + 8]);
      s.reversed = raw[pos + 10] & fmt::kLayoutSegmentReversed;
      pos += 12;
    }
  }
  if (pos != raw.size()) {
    *why = "layout body has " + std::to_string(raw.size() - pos) + " trailing bytes";
    return false;
  }
  return true;
}

}  // namespace

std::string tag_name(uint32_t tag) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = char((tag >> (8 * i)) & 0xFF);
    s += (c >= 32 && c < 127) ? c : '?';
  }
  return s;
}

uint32_t crc32c(const uint8_t* data, size_t size, uint32_t crc) {
  static uint32_t table[256];
  static bool init = false;
  if (!init) {
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (c & 1 ? 0x82F63B78u : 0);
      table[i] = c;
    }
    init = true;
  }
  crc = ~crc;
  for (size_t i = 0; i < size; ++i) crc = table[(crc ^ data[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

int GivFile::frame_count() const {
  if (have_sequence && sequence.frame_count != fmt::kUnknownCount) return int(sequence.frame_count);
  return int(frames.size());
}

std::string avc1_codec_string(const uint8_t* d, size_t n) {
  // The SPS starts profile_idc, constraint_set flags, level_idc: no emulation prevention byte can
  // fall among them (profile_idc and level_idc are never 0).
  for (size_t i = 0; i + 6 < n; ++i) {
    if (d[i] == 0 && d[i + 1] == 0 && d[i + 2] == 1 && (d[i + 3] & 0x1F) == 7) {
      char buf[16];
      std::snprintf(buf, sizeof buf, "avc1.%02X%02X%02X", d[i + 4], d[i + 5], d[i + 6]);
      return buf;
    }
  }
  return "";
}

GivFile parse_giv(const std::vector<uint8_t>& data) {
  GivFile g;
  g.bytes = data.size();
  if (data.size() < fmt::kFileHeaderSize || std::memcmp(data.data(), fmt::kMagic, 4) != 0) {
    g.problems.push_back("not a GIV file (the first bytes are not \\x89GIV)");
    return g;
  }
  g.version_major = data[4];
  g.version_minor = data[5];
  if (g.version_major != fmt::kVersionMajor) {
    g.problems.push_back("unsupported GIV version " + std::to_string(g.version_major) + "." +
                         std::to_string(g.version_minor));
    return g;
  }
  g.metadata_bytes = fmt::kFileHeaderSize;
  size_t pos = fmt::kFileHeaderSize;
  uint32_t current_segment = 0;
  bool in_segment = false;
  while (pos < data.size()) {
    if (data.size() - pos < fmt::kChunkOverhead) {
      g.problems.push_back("file is truncated: it ends inside a chunk header at byte " +
                           std::to_string(pos));
      break;
    }
    const uint32_t tag = rd32(&data[pos]);
    const uint32_t size = rd32(&data[pos + 4]);
    if (size > fmt::kMaxChunkSize || data.size() - pos - fmt::kChunkOverhead < size) {
      g.problems.push_back(at(tag, pos) + ": size " + std::to_string(size) +
                           " runs past the end of the file (truncated?)");
      break;
    }
    const uint8_t* p = &data[pos + fmt::kChunkHeaderSize];
    const uint32_t stored_crc = rd32(p + size);
    uint32_t crc = crc32c(&data[pos], 4);
    crc = crc32c(p, size, crc);
    ++g.chunks;
    const uint64_t offset = pos;
    pos += fmt::kChunkOverhead + size;
    if (crc != stored_crc) {
      ++g.crc_errors;
      g.problems.push_back(at(tag, offset) + ": CRC-32C mismatch");
      continue;
    }
    std::string why;
    if (tag == fmt::kTagAccessUnit) {
      if (size < fmt::kAccessUnitHeaderSize + 1) {
        g.problems.push_back(at(tag, offset) + ": too short");
        continue;
      }
      GivAccessUnit u;
      u.tier = p[0];
      u.idr = p[1] & fmt::kAccessUnitIdr;
      u.frame = rd32(p + 4);
      u.segment = current_segment;
      u.offset = offset;
      u.bytes = size - uint32_t(fmt::kAccessUnitHeaderSize);
      if (!in_segment) g.problems.push_back(at(tag, offset) + ": access unit before any SEGM");
      if (u.tier >= g.tier_bytes.size()) {
        g.problems.push_back(at(tag, offset) + ": tier " + std::to_string(u.tier) +
                             " is not in the sequence header");
        continue;
      }
      g.tier_bytes[u.tier] += u.bytes;
      g.tier_chunk_bytes[u.tier] += size + fmt::kChunkOverhead;
      if (g.tier_codec[u.tier].empty())
        g.tier_codec[u.tier] = avc1_codec_string(p + fmt::kAccessUnitHeaderSize, u.bytes);
      g.units.push_back(u);
      continue;
    }
    g.metadata_bytes += size + fmt::kChunkOverhead;
    if (tag == fmt::kTagSequenceHeader) {
      if (size < fmt::kSequenceHeaderFixedSize) {
        g.problems.push_back(at(tag, offset) + ": too short");
        continue;
      }
      g.have_sequence = true;
      g.sequence.fps_num = rd32(p);
      g.sequence.fps_den = rd32(p + 4);
      g.sequence.frame_count = rd32(p + 8);
      const uint8_t tiers = p[12];
      g.sequence.quant_mode = p[13];
      if (size < fmt::kSequenceHeaderFixedSize + tiers * fmt::kTierInfoSize) {
        g.problems.push_back(at(tag, offset) + ": too short for " + std::to_string(tiers) +
                             " tiers");
        continue;
      }
      g.sequence.tiers.resize(tiers);
      for (int t = 0; t < tiers; ++t) {
        const uint8_t* ti = p + fmt::kSequenceHeaderFixedSize + t * fmt::kTierInfoSize;
        g.sequence.tiers[t].grid_size = rd16(ti);
        g.sequence.tiers[t].bit_depth = ti[2];
        g.sequence.tiers[t].profile_idc = ti[3];
        g.sequence.tiers[t].chroma_format = ti[4];
        g.sequence.tiers[t].picture_layout = ti[5];  // reserved (0) in 1.0 files
      }
      g.tier_codec.assign(tiers, "");
      g.tier_bytes.assign(tiers, 0);
      g.tier_chunk_bytes.assign(tiers, 0);
    } else if (tag == fmt::kTagSegmentHeader) {
      if (size < fmt::kSegmentHeaderSize) {
        g.problems.push_back(at(tag, offset) + ": too short");
        continue;
      }
      GivSegment s;
      s.offset = offset;
      s.header.segment_index = rd32(p);
      s.header.first_frame = rd32(p + 4);
      s.header.frame_count = rd32(p + 8);
      s.header.layout_id = rd32(p + 12);
      current_segment = s.header.segment_index;
      in_segment = true;
      g.segments.push_back(s);
    } else if (tag == fmt::kTagLayout) {
      std::vector<uint8_t> raw;
      GivLayoutSummary ls;
      if (size < fmt::kLayoutFixedSize || !unzstd(p + 8, size - 8, rd32(p + 4), &raw, &why) ||
          !parse_layout(raw, &ls.layout, &why)) {
        g.problems.push_back(at(tag, offset) + ": " + (why.empty() ? "too short" : why));
        continue;
      }
      ls.layout.id = rd32(p);
      for (const auto& t : ls.layout.tiers) {
        std::vector<int> uses(ls.layout.paths.size(), 0);
        for (const auto& s : t.segments)
          if (s.path < uses.size()) ++uses[s.path];
        int unmated = 0;
        for (const auto& s : t.segments)
          if (s.path < uses.size() && uses[s.path] == 1) ++unmated;
        ls.unmated_segments.push_back(unmated);
      }
      g.layouts[ls.layout.id] = ls;
    } else if (tag == fmt::kTagFrameRecords) {
      std::vector<uint8_t> raw;
      if (size < 4 || !unzstd(p + 4, size - 4, rd32(p), &raw, &why)) {
        g.problems.push_back(at(tag, offset) + ": " + (why.empty() ? "too short" : why));
        continue;
      }
      if (raw.size() % fmt::kFrameRecordSize != 0) {
        g.problems.push_back(at(tag, offset) + ": records are not 24 bytes each");
        continue;
      }
      for (size_t k = 0; k < raw.size(); k += fmt::kFrameRecordSize) {
        fmt::FrameRecord r;
        r.layout_id = rd32(&raw[k]);
        r.flags = rd32(&raw[k + 4]);
        std::memcpy(r.origin, &raw[k + 8], 12);
        std::memcpy(&r.extent, &raw[k + 20], 4);
        g.frames.push_back(r);
      }
    } else if (tag == fmt::kTagIndex) {
      g.has_index = true;
      g.index_offset = offset;
    } else if (tag == fmt::kTagTail) {
      if (size >= 8 && rd64(p) != g.index_offset)
        g.problems.push_back(at(tag, offset) + ": index_offset " + std::to_string(rd64(p)) +
                             " does not point at the INDX chunk");
    } else if ((tag & 0xFF) >= 'a' && (tag & 0xFF) <= 'z') {  // ancillary
      ++g.ancillary_chunks;
    } else {
      g.problems.push_back(at(tag, offset) + ": unknown critical chunk");
    }
  }
  if (!g.have_sequence) g.problems.push_back("no sequence header (SEQH)");
  return g;
}

}  // namespace giv::cli
