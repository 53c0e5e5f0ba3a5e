// Mesh reconstruction from a decoded geometry image (normative text: spec/reconstruction.md).
// prepare() turns one tier of a layout into a weld map and precomputed tables; run() then builds a
// watertight indexed mesh from one picture without allocating.
#ifndef GIV_RECONSTRUCT_H
#define GIV_RECONSTRUCT_H

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "format.h"
#include "giv/giv_dec.h"

namespace giv::dec {

// A decoded picture. 8-bit: uint8_t samples; 10-bit: uint16_t in native endianness (plane
// pointers and strides then 2-byte aligned), values < 1024 (else GIV_ERR_CORRUPT).
// Picture layout 0 (planes): plane 0 = X, 1 = Y, 2 = Z (H.264 Y, Cb, Cr), N x N.
// Picture layout 1 (luma tiles): plane 0 is the 3P x P luma plane holding the X, Y, Z tiles
// (fmt::luma_tile_origin); planes 1 and 2 are not read.
struct Picture {
  const void* planes[3] = {nullptr, nullptr, nullptr};
  size_t stride_bytes[3] = {0, 0, 0};
  uint32_t width = 0, height = 0;
  uint8_t bit_depth = 0;
};

// Caller-owned output. Capacities must be at least max_vertices(N) / max_triangles(N). run() also
// uses these buffers as its scratch space, so on any error their contents are unspecified (the
// counts are then 0). normals may be null; otherwise it holds vertex_capacity * 3 floats.
struct MeshOut {
  float* positions = nullptr;  // vertex_capacity * 3
  uint32_t vertex_capacity = 0;
  uint32_t* indices = nullptr;  // triangle_capacity * 3
  uint32_t triangle_capacity = 0;
  float* normals = nullptr;  // nullable
  uint32_t vertex_count = 0;
  uint32_t triangle_count = 0;
};

class Reconstructor {
 public:
  // Once per layout change. Validates the tier layout (GIV_ERR_CORRUPT / GIV_ERR_INVALID_ARG with a
  // message) and builds the weld map. On error the reconstructor is left unprepared.
  giv_status prepare(const fmt::Layout& layout, size_t tier_index, const fmt::TierInfo& tier,
                     std::string* message);

  // Reconstructs one frame. Allocates nothing and touches no member state, so one prepared
  // reconstructor may serve several threads at once (each with its own MeshOut).
  // Errors: not prepared, bad picture size / bit depth / pointers, record of another layout,
  // capacity too small -> GIV_ERR_INVALID_ARG; 10-bit sample >= 1024, non-finite origin or bad
  // extent -> GIV_ERR_CORRUPT.
  giv_status run(const Picture& picture, const fmt::FrameRecord& record, MeshOut* out,
                 std::string* message) const;

  static uint32_t max_vertices(uint32_t n) { return n * n; }
  static uint32_t max_triangles(uint32_t n) { return n < 2 ? 0 : 2 * (n - 1) * (n - 1); }

  bool prepared() const { return n_ != 0; }
  uint32_t grid_size() const { return n_; }

 private:
  // A quad with a welded (non-singleton) corner. Its 4 possible triangles are
  // seam_tris_[4k .. 4k+3]:
  // diagonal a-c gives 4k, 4k+1; diagonal b-d gives 4k+2, 4k+3.
  struct SeamQuad {
    uint32_t x, y;
  };
  enum TriKind : uint8_t { kDegenerate = 0, kUnique = 1, kShared = 2 };
  struct SeamTri {
    uint32_t vtx[3];   // output index when every class is referenced
    uint32_t rank[3];  // number of uncertain classes with a smaller representative
    uint16_t unc[3];   // uncertain-class id + 1, or 0 for a sample that is always referenced
    TriKind kind;
    uint8_t positive;  // orientation relative to the sorted class triple (kShared only)
  };
  // A group of >= 2 possible triangles on the same class triple; members in generation order.
  struct SharedGroup {
    uint32_t first, count;  // into group_members_
  };
  // Emission program, raster order of quads: a run of quads whose 4 corners are singletons, or
  // one seam quad.
  struct EmitOp {
    uint32_t y, x0, count;  // count == 0: seam quad index in x0
    uint32_t top, bottom;   // output index of (x0, y) and (x0, y + 1)
    uint32_t top_rank, bottom_rank;
  };
  // Position program, raster order of representatives: a run of always-referenced singletons, or
  // one uncertain class.
  struct PosOp {
    uint32_t x, y, count;  // count == 0: uncertain class id in x
  };
  struct UncertainClass {
    uint32_t rep;           // lowest raster index
    uint32_t first, count;  // members in class_members_ (x | y << 16)
  };

  // run() after the picture size check, on N x N planes (a view into the luma tiles for layout 1).
  giv_status run_view(const Picture& picture, const fmt::FrameRecord& record, MeshOut* out,
                      std::string* message) const;
  template <typename T>
  giv_status run_typed(const Picture& picture, const fmt::FrameRecord& record, MeshOut* out,
                       std::string* message) const;

  uint32_t n_ = 0;
  uint8_t bit_depth_ = 0;
  uint8_t picture_layout_ = 0;
  uint32_t layout_id_ = 0;
  std::vector<SeamQuad> seam_quads_;
  std::vector<SeamTri> seam_tris_;
  std::vector<SharedGroup> groups_;
  std::vector<uint32_t> group_members_;
  std::vector<EmitOp> emit_ops_;
  std::vector<PosOp> pos_ops_;
  std::vector<UncertainClass> uncertain_;
  std::vector<uint32_t> class_members_;
  uint32_t classes_ = 0;           // weld classes (= vertices when all are referenced)
  uint32_t simple_triangles_ = 0;  // triangles emitted by the singleton runs
  size_t scratch_bytes_ = 0;       // run() scratch carved from out->positions
};

}  // namespace giv::dec

#endif  // GIV_RECONSTRUCT_H
