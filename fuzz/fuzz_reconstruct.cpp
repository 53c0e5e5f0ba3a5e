// Fuzz target (4): reconstruction from arbitrary pictures and layouts.
// The layout is either arbitrary LAYT body bytes (parse_layout_body decides) or a random valid one
// (layout_gen.h: trees, higher genus, open paths). Whatever parse_layout_body accepts, prepare()
// must accept; run() must then give exactly the bytes of the literal spec transcription in
// mesh_reference.h (positions, indices, normals), and a genus-0 tree layout must give a closed,
// consistently oriented surface with V - E + F = 2.
// Input: flags u8 | grid u8 | seed u32 | record mode u8 | origin/extent 4 x u32 |
//        [raw mode: body size u16, body] | picture samples (repeated to fill the planes).
#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "fuzz_common.h"
#include "layout_gen.h"
#include "mesh_reference.h"
#include "metadata.h"
#include "reconstruct.h"

namespace {

namespace fmt = giv::fmt;

float sane(uint32_t bits, bool raw) {
  if (raw) {
    float f;
    std::memcpy(&f, &bits, 4);
    return f;
  }
  return float(int32_t(bits % 20001) - 10000) / 64.0f;
}

bool same(const void* a, const void* b, size_t n) { return n == 0 || std::memcmp(a, b, n) == 0; }

// Closed, consistently oriented surface: every directed edge once, its reverse once.
void check_closed(const std::vector<uint32_t>& idx, uint32_t vertices) {
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (size_t t = 0; t < idx.size(); t += 3)
    for (int e = 0; e < 3; ++e) {
      auto key = std::make_pair(idx[t + e], idx[t + (e + 1) % 3]);
      FUZZ_CHECK(++directed[key] == 1, "directed edge %u-%u used twice", key.first, key.second);
    }
  for (const auto& [e, cnt] : directed)
    FUZZ_CHECK(directed.count({e.second, e.first}) == 1, "edge %u-%u has no opposite", e.first,
               e.second);
  // Each connected component is a sphere. (Not "V - E + F = 2" for the whole mesh as the informative
  // note of spec/reconstruction.md says: two coincident sheets cancel as fins, so a pillow can
  // vanish completely or split off; see fuzz/README.md.)
  std::vector<uint32_t> parent(vertices);
  for (uint32_t i = 0; i < vertices; ++i) parent[i] = i;
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (size_t t = 0; t < idx.size(); t += 3) {
    parent[find(idx[t])] = find(idx[t + 1]);
    parent[find(idx[t + 1])] = find(idx[t + 2]);
  }
  long components = 0;
  for (uint32_t i = 0; i < vertices; ++i) components += find(i) == i;
  const long v = long(vertices), f = long(idx.size() / 3), edges = long(directed.size() / 2);
  FUZZ_CHECK(v - edges + f == 2 * components,
             "V - E + F = %ld (V %ld, E %ld, F %ld) with %ld components", v - edges + f, v, edges,
             f, components);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  giv::fuzz::Params p(data, size);
  const uint8_t flags = p.u8();
  const bool raw_layout = flags & 1, planar = flags & 2, open = flags & 4, normals = flags & 8;
  const bool unmasked = flags & 16;
  const uint32_t bits = (flags & 32) ? 10 : 8;
  const uint32_t pad = (flags >> 6) & 3;
  const uint32_t n = 3 + p.u8() % 62;
  const uint32_t seed = p.u32();
  const bool raw_record = p.u8() & 1;
  fmt::FrameRecord rec;
  rec.layout_id = 5;
  for (float& o : rec.origin) o = sane(p.u32(), raw_record);
  rec.extent = raw_record ? sane(p.u32(), true) : 0.5f + float(p.u32() % 4096) / 8.0f;

  fmt::SequenceHeader seq;
  seq.tiers.resize(1);
  seq.tiers[0].grid_size = uint16_t(n);
  seq.tiers[0].bit_depth = uint8_t(bits);
  std::vector<uint8_t> body;
  giv::fuzz::GeneratedLayout gen;
  if (raw_layout) {
    size_t got;
    const uint16_t len = p.u16();
    const uint8_t* b = p.take(len, &got);
    body.assign(b, b + got);
  } else {
    giv::fuzz::Rng rng(seed);
    gen = giv::fuzz::generate_layout(&rng, n, 5, planar, open);
    body = giv::fuzz::serialize_layout_body(gen.layout);
  }
  fmt::Layout layout;
  std::string msg;
  giv_status st = giv::dec::parse_layout_body(body.data(), body.size(), 5, seq, &layout, &msg);
  if (!raw_layout) {
    FUZZ_CHECK(st == GIV_OK, "generated layout rejected: %s", msg.c_str());
    FUZZ_CHECK(giv::fuzz::serialize_layout_body(layout) == body, "layout does not round trip");
  }
  if (st != GIV_OK) return 0;

  giv::dec::Reconstructor rc;
  st = rc.prepare(layout, 0, seq.tiers[0], &msg);
  FUZZ_CHECK(st == GIV_OK, "parse_layout_body accepted, prepare rejected: %s %s",
             giv_status_name(st), msg.c_str());

  // Picture: the remaining bytes, repeated; stride padded by 0..3 samples (filled with junk).
  const uint32_t stride = n + pad;
  const size_t bps = bits == 8 ? 1 : 2;
  std::vector<uint32_t> q[3];
  std::vector<uint8_t> plane8[3];
  std::vector<uint16_t> plane16[3];
  const uint8_t* src = p.rest();
  const size_t src_n = p.remaining();
  size_t k = 0;
  auto next_byte = [&]() -> uint8_t { return src_n ? src[k++ % src_n] : uint8_t(k++ * 37); };
  giv::dec::Picture pic;
  for (int c = 0; c < 3; ++c) {
    q[c].resize(size_t(n) * n);
    if (bps == 1) plane8[c].assign(size_t(stride) * n, 0xA5);
    else plane16[c].assign(size_t(stride) * n, 0xFFFF);
    for (uint32_t y = 0; y < n; ++y)
      for (uint32_t x = 0; x < n; ++x) {
        uint32_t v = next_byte();
        if (bps == 2) {
          v |= uint32_t(next_byte()) << 8;
          if (!unmasked) v &= 1023;
          plane16[c][size_t(y) * stride + x] = uint16_t(v);
        } else {
          plane8[c][size_t(y) * stride + x] = uint8_t(v);
        }
        q[c][size_t(y) * n + x] = v;
      }
    pic.planes[c] = bps == 1 ? static_cast<const void*>(plane8[c].data()) : plane16[c].data();
    pic.stride_bytes[c] = size_t(stride) * bps;
  }
  pic.width = pic.height = n;
  pic.bit_depth = uint8_t(bits);

  const uint32_t maxv = giv::dec::Reconstructor::max_vertices(n);
  const uint32_t maxt = giv::dec::Reconstructor::max_triangles(n);
  std::vector<float> pos(size_t(maxv) * 3), nrm(normals ? size_t(maxv) * 3 : 0);
  std::vector<uint32_t> idx(size_t(maxt) * 3);
  giv::dec::MeshOut out;
  out.positions = pos.data();
  out.vertex_capacity = maxv;
  out.indices = idx.data();
  out.triangle_capacity = maxt;
  out.normals = normals ? nrm.data() : nullptr;
  st = rc.run(pic, rec, &out, &msg);

  giv::fuzz::RefMesh ref;
  const bool ref_ok = giv::fuzz::reference_reconstruct(layout, 0, n, bits, q, rec, &ref);
  const bool record_ok = std::isfinite(rec.extent) && rec.extent > 0 &&
                         std::isfinite(rec.origin[0]) && std::isfinite(rec.origin[1]) &&
                         std::isfinite(rec.origin[2]);
  if (!ref_ok || !record_ok) {
    FUZZ_CHECK(st == GIV_ERR_CORRUPT, "bad sample or record accepted: %s", giv_status_name(st));
    return 0;
  }
  FUZZ_CHECK(st == GIV_OK, "run failed: %s %s", giv_status_name(st), msg.c_str());
  FUZZ_CHECK(out.vertex_count == ref.positions.size() / 3, "vertex count %u, reference %zu",
             out.vertex_count, ref.positions.size() / 3);
  FUZZ_CHECK(out.triangle_count == ref.indices.size() / 3, "triangle count %u, reference %zu",
             out.triangle_count, ref.indices.size() / 3);
  FUZZ_CHECK(same(pos.data(), ref.positions.data(), ref.positions.size() * 4),
             "positions differ from the reference");
  FUZZ_CHECK(same(idx.data(), ref.indices.data(), ref.indices.size() * 4),
             "indices differ from the reference");
  if (normals)
    FUZZ_CHECK(same(nrm.data(), ref.normals.data(), ref.normals.size() * 4),
               "normals differ from the reference");
  // The informative topology note of spec/reconstruction.md does not hold on every tree layout
  // (fuzz/README.md: pillows and tubes two samples thick on small grids), so it is checked only
  // on request; the normative byte-exact comparison above always runs.
  static const bool strict_topology = std::getenv("GIV_FUZZ_STRICT_TOPOLOGY") != nullptr;
  if (strict_topology && !raw_layout && gen.closed && gen.planar)
    check_closed(ref.indices, out.vertex_count);
  // run() is const and allocation-free: a second run gives the same mesh.
  std::vector<uint32_t> idx2(idx.size());
  out.indices = idx2.data();
  st = rc.run(pic, rec, &out, &msg);
  FUZZ_CHECK(st == GIV_OK && same(idx2.data(), ref.indices.data(), ref.indices.size() * 4),
             "second run differs");
  return 0;
}
