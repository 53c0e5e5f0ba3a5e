// Incremental chunk parser (spec/container.md): buffers pushed bytes and hands out complete,
// CRC-checked chunks. Splitting the input anywhere gives the same sequence of results.
#ifndef GIV_CONTAINER_H
#define GIV_CONTAINER_H

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "format.h"
#include "giv/giv_dec.h"

namespace giv::dec {

// Bytes the decoder holds, checked against giv_settings.max_memory before each allocation.
class MemoryBudget {
 public:
  explicit MemoryBudget(uint64_t limit) : limit_(limit) {}
  bool charge(uint64_t bytes) {
    if (bytes > limit_ || used_ > limit_ - bytes) return false;
    used_ += bytes;
    return true;
  }
  void release(uint64_t bytes) { used_ = bytes > used_ ? 0 : used_ - bytes; }
  uint64_t used() const { return used_; }
  uint64_t limit() const { return limit_; }

 private:
  uint64_t limit_;
  uint64_t used_ = 0;
};

struct Chunk {
  uint32_t tag = 0;
  uint64_t offset = 0;  // file offset of the chunk's first (tag) byte
  const uint8_t* payload = nullptr;
  uint32_t size = 0;
};

// "SEQH" or "0x12345678" for a tag that is not printable.
std::string tag_name(uint32_t tag);
bool is_ancillary(uint32_t tag);

// Checks a complete chunk held in data[0, size): framing, tag, size limit and CRC.
// Returns NEED_MORE_DATA if data holds less than the whole chunk (chunk->size is then set once
// the header is complete, 0 before).
giv_status parse_chunk(const uint8_t* data, size_t size, uint64_t offset, uint32_t max_chunk_size,
                       bool verify_crc, Chunk* chunk, std::string* message);

class ChunkReader {
 public:
  ChunkReader(MemoryBudget* budget, uint32_t max_chunk_size, bool verify_crc);
  ~ChunkReader();
  ChunkReader(const ChunkReader&) = delete;
  ChunkReader& operator=(const ChunkReader&) = delete;

  // Drops all buffered bytes; the next byte pushed is at file offset `offset`. When
  // expect_file_header, the first structure is the 8-byte file header.
  void reset(uint64_t offset, bool expect_file_header);
  // Copies bytes in (LIMIT if the buffer would exceed the memory budget).
  giv_status append(const uint8_t* data, size_t size, std::string* message);
  void set_end_of_input() { end_of_input_ = true; }
  bool end_of_input() const { return end_of_input_; }
  // Number of bytes still needed to complete the structure being read, as far as the buffered
  // bytes tell (0: it is complete): bounded pushes use it to buffer at most one chunk.
  size_t bytes_wanted() const;
  // True when no byte is buffered past the last structure returned.
  bool at_boundary() const { return pos_ == buf_.size(); }
  uint64_t offset() const { return base_offset_ + pos_; }
  // Pointer to the buffered byte at file offset `offset`. The last chunk returned by next() stays
  // buffered until release() (append() then drops it and moves the buffer); nullptr if absent.
  const uint8_t* at(uint64_t offset) const;
  void release() { keep_ = pos_; }

  // OK (header filled), NEED_MORE_DATA, TRUNCATED (after end of input) or an error.
  giv_status read_file_header(uint8_t header[fmt::kFileHeaderSize], std::string* message);
  // OK (chunk valid until release() and the next append(); next() releases the previous one),
  // NEED_MORE_DATA, TRUNCATED or an error. At a clean boundary after end of input returns
  // END_OF_STREAM.
  giv_status next(Chunk* chunk, std::string* message);

 private:
  void compact();

  MemoryBudget* budget_;
  uint32_t max_chunk_size_;
  bool verify_crc_;
  std::vector<uint8_t> buf_;
  size_t charged_ = 0;  // capacity charged to the budget
  size_t pos_ = 0;
  size_t keep_ = 0;  // start of the last chunk returned: bytes before it may be dropped
  uint64_t base_offset_ = 0;
  bool expect_file_header_ = true;
  bool end_of_input_ = false;
};

}  // namespace giv::dec

#endif  // GIV_CONTAINER_H
