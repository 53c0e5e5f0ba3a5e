// Chunk framing: tag | size | payload | CRC-32C(tag || payload).
#include "container.h"

#include <cstdio>
#include <cstring>

#include "bytes.h"
#include "crc32c.h"

namespace giv::dec {
namespace {

bool is_alnum(uint8_t c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9');
}

bool is_known(uint32_t tag) {
  return tag == fmt::kTagSequenceHeader || tag == fmt::kTagSegmentHeader ||
         tag == fmt::kTagLayout || tag == fmt::kTagFrameRecords || tag == fmt::kTagAccessUnit ||
         tag == fmt::kTagIndex || tag == fmt::kTagTail;
}

}  // namespace

std::string tag_name(uint32_t tag) {
  char s[12];
  const uint8_t b[4] = {uint8_t(tag), uint8_t(tag >> 8), uint8_t(tag >> 16), uint8_t(tag >> 24)};
  if (is_alnum(b[0]) && is_alnum(b[1]) && is_alnum(b[2]) && is_alnum(b[3]))
    std::snprintf(s, sizeof s, "%c%c%c%c", b[0], b[1], b[2], b[3]);
  else
    std::snprintf(s, sizeof s, "0x%08X", unsigned(tag));
  return s;
}

bool is_ancillary(uint32_t tag) {
  const uint8_t c = uint8_t(tag);
  return c >= 'a' && c <= 'z';
}

giv_status parse_chunk(const uint8_t* data, size_t size, uint64_t offset, uint32_t max_chunk_size,
                       bool verify_crc, Chunk* chunk, std::string* message) {
  chunk->size = 0;
  if (size < fmt::kChunkHeaderSize) return GIV_ERR_NEED_MORE_DATA;
  const uint32_t tag = load_u32(data);
  const uint32_t payload_size = load_u32(data + 4);
  auto where = [&] { return "chunk at byte " + std::to_string(offset) + ": "; };
  for (int i = 0; i < 4; ++i) {
    if (!is_alnum(uint8_t(tag >> (8 * i)))) {
      *message = where() + "tag " + tag_name(tag) + " is not alphanumeric (not a chunk)";
      return GIV_ERR_CORRUPT;
    }
  }
  if (!is_known(tag) && !is_ancillary(tag)) {
    *message = tag_name(tag) + " " + where() + "unknown critical chunk";
    return GIV_ERR_UNSUPPORTED;
  }
  const uint32_t limit = max_chunk_size < fmt::kMaxChunkSize ? max_chunk_size : fmt::kMaxChunkSize;
  if (payload_size > limit) {
    *message = tag_name(tag) + " " + where() + "size " + std::to_string(payload_size) +
               " > max_chunk_size " + std::to_string(limit);
    return GIV_ERR_LIMIT;
  }
  chunk->tag = tag;
  chunk->offset = offset;
  chunk->size = payload_size;
  const size_t total = fmt::kChunkOverhead + size_t(payload_size);
  if (size < total) return GIV_ERR_NEED_MORE_DATA;
  chunk->payload = data + fmt::kChunkHeaderSize;
  if (verify_crc) {
    const uint32_t stored = load_u32(data + fmt::kChunkHeaderSize + payload_size);
    uint32_t crc = crc32c_update(0, data, 4);
    crc = crc32c_update(crc, chunk->payload, payload_size);
    if (crc != stored) {
      char hex[40];
      std::snprintf(hex, sizeof hex, "CRC 0x%08X, computed 0x%08X", unsigned(stored),
                    unsigned(crc));
      *message = tag_name(tag) + " " + where() + hex;
      return GIV_ERR_CORRUPT;
    }
  }
  return GIV_OK;
}

ChunkReader::ChunkReader(MemoryBudget* budget, uint32_t max_chunk_size, bool verify_crc)
    : budget_(budget), max_chunk_size_(max_chunk_size), verify_crc_(verify_crc) {}

ChunkReader::~ChunkReader() {
  budget_->release(charged_);
}

void ChunkReader::reset(uint64_t offset, bool expect_file_header) {
  buf_.clear();
  pos_ = 0;
  keep_ = 0;
  base_offset_ = offset;
  expect_file_header_ = expect_file_header;
  end_of_input_ = false;
}

void ChunkReader::compact() {
  // Bytes before the kept chunk are dropped; pointers into the buffer are invalid afterwards.
  if (keep_ == 0) return;
  buf_.erase(buf_.begin(), buf_.begin() + ptrdiff_t(keep_));
  base_offset_ += keep_;
  pos_ -= keep_;
  keep_ = 0;
}

const uint8_t* ChunkReader::at(uint64_t offset) const {
  if (offset < base_offset_ + keep_ || offset >= base_offset_ + buf_.size()) return nullptr;
  return buf_.data() + size_t(offset - base_offset_);
}

giv_status ChunkReader::append(const uint8_t* data, size_t size, std::string* message) {
  if (size == 0) return GIV_OK;
  compact();
  const size_t needed = buf_.size() + size;
  if (needed < size) return GIV_ERR_LIMIT;
  if (needed > buf_.capacity()) {
    size_t cap = buf_.capacity() * 2;
    if (cap < needed) cap = needed;
    // Grow geometrically, but never past what the budget allows.
    const uint64_t room = budget_->limit() - budget_->used() + charged_;
    if (cap > room) cap = needed;
    if (needed > room) {
      *message = "input buffer of " + std::to_string(needed) + " bytes exceeds max_memory " +
                 std::to_string(budget_->limit()) + " (push in smaller pieces)";
      return GIV_ERR_LIMIT;
    }
    buf_.reserve(cap);
    budget_->release(charged_);
    charged_ = buf_.capacity();
    budget_->charge(charged_);
  }
  buf_.insert(buf_.end(), data, data + size);
  return GIV_OK;
}

size_t ChunkReader::bytes_wanted() const {
  const size_t have = buf_.size() - pos_;
  if (expect_file_header_) return have >= fmt::kFileHeaderSize ? 0 : fmt::kFileHeaderSize - have;
  if (have < fmt::kChunkHeaderSize) return fmt::kChunkHeaderSize - have;
  const uint32_t size = load_u32(buf_.data() + pos_ + 4);
  if (size > max_chunk_size_ || size > fmt::kMaxChunkSize) return 0;  // next() reports LIMIT
  const size_t total = fmt::kChunkOverhead + size_t(size);
  return total > have ? total - have : 0;
}

giv_status ChunkReader::read_file_header(uint8_t header[fmt::kFileHeaderSize],
                                         std::string* message) {
  if (!expect_file_header_) return GIV_ERR_INTERNAL;
  if (buf_.size() - pos_ < fmt::kFileHeaderSize) {
    if (!end_of_input_) return GIV_ERR_NEED_MORE_DATA;
    *message =
        "file header: input ends after " + std::to_string(buf_.size() - pos_) + " of 8 bytes";
    return GIV_ERR_TRUNCATED;
  }
  std::memcpy(header, buf_.data() + pos_, fmt::kFileHeaderSize);
  pos_ += fmt::kFileHeaderSize;
  expect_file_header_ = false;
  return GIV_OK;
}

giv_status ChunkReader::next(Chunk* chunk, std::string* message) {
  if (expect_file_header_) return GIV_ERR_INTERNAL;
  const size_t have = buf_.size() - pos_;
  giv_status st =
      parse_chunk(buf_.data() + pos_, have, offset(), max_chunk_size_, verify_crc_, chunk, message);
  if (st == GIV_ERR_NEED_MORE_DATA && end_of_input_) {
    if (have == 0) return GIV_END_OF_STREAM;
    *message = "chunk at byte " + std::to_string(offset()) + ": input ends after " +
               std::to_string(have) + " bytes of " +
               (chunk->size || have >= fmt::kChunkHeaderSize
                    ? std::to_string(fmt::kChunkOverhead + size_t(chunk->size))
                    : std::string("its 8-byte header"));
    if (have >= fmt::kChunkHeaderSize) *message = tag_name(chunk->tag) + " " + *message;
    return GIV_ERR_TRUNCATED;
  }
  if (st != GIV_OK) return st;
  keep_ = pos_;  // releases the previous chunk, keeps this one
  pos_ += fmt::kChunkOverhead + size_t(chunk->size);
  return GIV_OK;
}

}  // namespace giv::dec
