// giv_conformance_gen OUTDIR: writes the hand-built conformance vectors and the must_reject files.
// Every vector comes from a fixed recipe below (analytic surfaces, fixed QP, x264 with one thread:
// deterministic). The expected values in each test.json are computed here from the encoder side,
// independently of libdec's parsers and reconstruction:
//   container: MD5 of the access units as the writer stored them, per tier, in decode order;
//   metadata:  MD5 of every raw LAYT / FREC body as the writer serialized it;
//   video:     MD5 of every plane of every frame as libavcodec decodes it (= the source images for
//              lossless vectors, which is checked here);
//   mesh:      MD5 of the canonical mesh (spec/reconstruction.md rule 9) computed by the literal
//              transcription of the spec in fuzz/mesh_reference.h from those decoded planes.
// The must_reject files are byte-level edits of a valid stream; each lists the exact status.
#include <zstd.h>

#include <cmath>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "container_writer.hpp"
#include "crc32c.h"
#include "format.h"
#include "giv_dec_avcodec.h"
#include "h264_encoder.hpp"
#include "md5.h"
#include "mesh_reference.h"

namespace fs = std::filesystem;
namespace fmt = giv::fmt;
using giv::conf::Md5;

namespace {

enum class Shape { kSphere, kTorus, kDisc };
enum class LayoutKind { kMeridian, kFourFold, kTorus, kDisc };

struct TierSpec {
  uint16_t n;
  uint8_t bits;
  bool tiles = false;  // picture_layout 1: 8-bit 4:2:0 High profile, X, Y, Z as luma tiles
};
struct SegmentSpec {
  uint32_t frames;
  LayoutKind layout;
};
struct Recipe {
  std::string id, description;
  std::vector<std::string> spec;
  std::vector<TierSpec> tiers;
  std::vector<SegmentSpec> segments;
  Shape shape = Shape::kSphere;
  int qp = 24;
  bool lossless = false;
  bool live = false;  // frame_count unknown in SEQH, no INDX/TAIL
  int b_frames = 0;
  // must_reject only (no test.json): the luma tiles' H.264 pictures are coded for this grid size
  // instead of the tier's (a picture of the wrong tile geometry).
  uint16_t tiles_coded_n = 0;
};

const double kPi = 3.14159265358979323846;

// Positions of the analytic surfaces at grid (u, v) in [0, 1]^2; consistent with the layouts'
// welds (sphere: (x,0)~(0,x), (L,y)~(y,L); torus: periodic; disc: open).
void surface(Shape s, double u, double v, uint32_t frame, double p[3]) {
  const double t = 0.15 * frame;
  if (s == Shape::kSphere) {
    const double w = 0.5 * (u + v), d = u - v, dmax = 2 * std::min(w, 1 - w);
    const double phi = (dmax > 1e-12 ? kPi * d / dmax : 0) + t, theta = kPi * w;
    const double r = 1.0 + 0.05 * frame;
    p[0] = r * std::sin(theta) * std::cos(phi);
    p[1] = r * std::sin(theta) * std::sin(phi);
    p[2] = r * std::cos(theta);
  } else if (s == Shape::kTorus) {
    const double a = 2 * kPi * u, b = 2 * kPi * v + t;
    p[0] = (1 + 0.4 * std::cos(b)) * std::cos(a);
    p[1] = (1 + 0.4 * std::cos(b)) * std::sin(a);
    p[2] = 0.4 * std::sin(b);
  } else {
    p[0] = 2 * u - 1;
    p[1] = 2 * v - 1;
    p[2] = 0.3 * std::sin(kPi * u) * std::sin(kPi * v) + 0.05 * frame;
  }
}

fmt::TierLayout tier_layout(LayoutKind k, uint16_t n) {
  const uint32_t l = n - 1u;
  fmt::TierLayout t;
  t.grid_size = n;
  auto seg = [&](uint32_t start, uint32_t len, uint16_t path, bool rev) {
    fmt::LayoutSegment s;
    s.start = start;
    s.length = len;
    s.path = path;
    s.reversed = rev;
    t.segments.push_back(s);
  };
  switch (k) {
    case LayoutKind::kMeridian: seg(0, 2 * l, 0, false), seg(2 * l, 2 * l, 0, true); break;
    case LayoutKind::kFourFold:
      seg(0, l, 0, false), seg(l, l, 1, false), seg(2 * l, l, 1, true), seg(3 * l, l, 0, true);
      break;
    case LayoutKind::kTorus:
      seg(0, l, 0, false), seg(l, l, 1, false), seg(2 * l, l, 0, true), seg(3 * l, l, 1, true);
      break;
    case LayoutKind::kDisc: seg(0, 4 * l, 0, false); break;
  }
  return t;
}

fmt::Layout make_layout(LayoutKind k, uint32_t id, const std::vector<TierSpec>& tiers) {
  fmt::Layout l;
  l.id = id;
  switch (k) {
    case LayoutKind::kMeridian: l.node_count = 2, l.paths = {{0, 1}}; break;
    case LayoutKind::kFourFold: l.node_count = 3, l.paths = {{0, 1}, {1, 2}}; break;
    case LayoutKind::kTorus: l.genus = 1, l.node_count = 1, l.paths = {{0, 0}, {0, 0}}; break;
    case LayoutKind::kDisc: l.node_count = 1, l.paths = {{0, 0}}; break;
  }
  for (const TierSpec& t : tiers) l.tiers.push_back(tier_layout(k, t.n));
  return l;
}

struct Frame {  // one frame of one tier: source and decoded planes
  giv::enc::PlanarImage source;
  std::vector<uint32_t> decoded[3];  // N x N coordinate images (luma tiles: cut out of the luma)
  std::string picture_md5[3];        // luma tiles: MD5 of the decoded Y, Cb, Cr planes as output
};

std::string json_str(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

std::string plane_md5(const std::vector<uint32_t>& q, uint8_t bits) {
  Md5 m;
  for (uint32_t v : q) {
    const uint8_t b[2] = {uint8_t(v), uint8_t(v >> 8)};
    m.update(b, bits > 8 ? 2 : 1);
  }
  return m.hex();
}

std::string mesh_md5(const giv::fuzz::RefMesh& mesh, uint32_t* verts, uint32_t* tris) {
  Md5 m;
  *verts = uint32_t(mesh.positions.size() / 3);
  *tris = uint32_t(mesh.indices.size() / 3);
  m.update_u32(*verts);
  m.update_u32(*tris);
  for (float f : mesh.positions) {
    uint32_t b;
    std::memcpy(&b, &f, 4);
    m.update_u32(b);
  }
  for (uint32_t i : mesh.indices) m.update_u32(i);
  return m.hex();
}

bool write_file(const fs::path& p, const std::vector<uint8_t>& bytes) {
  FILE* f = std::fopen(p.string().c_str(), "wb");
  if (!f) return false;
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  return std::fclose(f) == 0 && ok;
}
bool write_text(const fs::path& p, const std::string& s) {
  return write_file(p, std::vector<uint8_t>(s.begin(), s.end()));
}

// Decodes one tier's access units with libavcodec; fills decoded planes per frame.
bool decode_tier(const std::vector<std::vector<uint8_t>>& aus, const std::vector<uint32_t>& frames,
                 uint8_t bits, uint16_t n, bool tiles, std::map<uint32_t, Frame>* out) {
  giv_avc_decoder* d = nullptr;
  if (giv_avc_create(1, &d) != GIV_OK) return false;
  size_t got = 0;
  bool ok = true;
  auto take = [&](giv_status st, const giv_picture& pic, uint32_t frame) {
    if (st != GIV_OK) return;
    Frame& f = (*out)[frame];
    if (tiles) {
      // spec/video.md, written out here independently of format.h: P = 16 * ceil(N / 16), the
      // picture is 3P x P, coordinate c of sample (x, y) is luma (c * P + x, y).
      const uint32_t p = (n + 15u) / 16u * 16u;
      if (pic.width != 3 * p || pic.height != p || pic.bit_depth != 8) {
        ok = false;
        return;
      }
      for (int c = 0; c < 3; ++c) {
        const uint32_t w = c ? (pic.width + 1) / 2 : pic.width, h = c ? (pic.height + 1) / 2 : p;
        Md5 m;
        for (uint32_t y = 0; y < h; ++y)
          m.update(static_cast<const uint8_t*>(pic.planes[c]) + y * pic.stride_bytes[c], w);
        f.picture_md5[c] = m.hex();
        f.decoded[c].resize(size_t(n) * n);
        for (uint32_t y = 0; y < n; ++y)
          for (uint32_t x = 0; x < n; ++x)
            f.decoded[c][size_t(y) * n + x] =
                static_cast<const uint8_t*>(pic.planes[0])[y * pic.stride_bytes[0] + c * p + x];
      }
      ++got;
      return;
    }
    for (int c = 0; c < 3; ++c) {
      f.decoded[c].resize(size_t(n) * n);
      for (uint32_t y = 0; y < n; ++y)
        for (uint32_t x = 0; x < n; ++x) {
          const uint8_t* row = static_cast<const uint8_t*>(pic.planes[c]) + y * pic.stride_bytes[c];
          f.decoded[c][size_t(y) * n + x] =
              bits > 8 ? reinterpret_cast<const uint16_t*>(row)[x] : row[x];
        }
    }
    ++got;
  };
  for (size_t i = 0; i < aus.size(); ++i) {
    if (giv_avc_send(d, aus[i].data(), aus[i].size(), frames[i]) != GIV_OK) return false;
    giv_picture pic;
    uint32_t fr;
    giv_status st;
    while ((st = giv_avc_receive(d, &pic, &fr)) == GIV_OK) take(st, pic, fr);
  }
  if (giv_avc_flush(d) != GIV_OK) return false;
  giv_picture pic;
  uint32_t fr;
  giv_status st;
  while ((st = giv_avc_receive(d, &pic, &fr)) == GIV_OK) take(st, pic, fr);
  giv_avc_destroy(&d);
  return ok && got == aus.size();
}

// Writes DIR/stream.giv and DIR/test.json; meshes from the reference reconstruction.
std::vector<uint8_t> emit_vector(const Recipe& r, const std::string& recipe,
                                 const std::vector<uint8_t>& file, uint32_t total,
                                 const std::vector<std::string>& layout_md5,
                                 const std::vector<std::string>& record_md5,
                                 const std::vector<uint32_t>& au_count, std::vector<Md5>& container,
                                 std::vector<std::map<uint32_t, Frame>>& frames,
                                 std::map<uint32_t, fmt::Layout>& frame_layout,
                                 std::map<uint32_t, fmt::FrameRecord>& frame_record,
                                 const fs::path& dir) {
  // test.json
  std::string j = "{\n  \"id\": " + json_str(r.id) + ",\n  \"description\": " +
                  json_str(r.description) + ",\n  \"spec\": [";
  for (size_t i = 0; i < r.spec.size(); ++i) j += (i ? ", " : "") + json_str(r.spec[i]);
  j += "],\n  \"recipe\": " + json_str(recipe) + ",\n";
  j += "  \"stream_md5\": " + json_str(Md5::of(file.data(), file.size())) + ",\n";
  j += "  \"stream_bytes\": " + std::to_string(file.size()) + ",\n";
  j += "  \"frame_count\": " + std::to_string(r.live ? 0xFFFFFFFFu : total) + ",\n";
  j += "  \"frames_decoded\": " + std::to_string(total) + ",\n";
  j += "  \"segments\": " + std::to_string(r.segments.size()) + ",\n";
  j += "  \"has_index\": " + std::string(r.live ? "false" : "true") + ",\n";
  j += "  \"lossless\": " + std::string(r.lossless ? "true" : "false") + ",\n";
  j += "  \"metadata\": {\"layouts\": [";
  for (size_t i = 0; i < layout_md5.size(); ++i) j += (i ? ", " : "") + json_str(layout_md5[i]);
  j += "], \"frame_records\": [";
  for (size_t i = 0; i < record_md5.size(); ++i) j += (i ? ", " : "") + json_str(record_md5[i]);
  j += "]},\n  \"tiers\": [\n";
  for (size_t t = 0; t < r.tiers.size(); ++t) {
    const TierSpec& ts = r.tiers[t];
    j += "    {\"tier\": " + std::to_string(t) + ", \"grid_size\": " + std::to_string(ts.n) +
         ", \"bit_depth\": " + std::to_string(ts.bits) +
         ", \"picture_layout\": " + std::to_string(ts.tiles ? 1 : 0) +
         ", \"access_units\": " + std::to_string(au_count[t]) +
         ", \"container_md5\": " + json_str(container[t].hex()) + ",\n     \"frames\": [\n";
    size_t k = 0;
    for (auto& [fi, fr] : frames[t]) {
      if (r.lossless && !ts.tiles && !fr.source.plane[0].empty())
        for (int c = 0; c < 3; ++c) {
          std::vector<uint32_t> src(fr.source.plane[c].begin(), fr.source.plane[c].end());
          if (src != fr.decoded[c]) {
            std::fprintf(stderr, "%s: lossless frame %u plane %d differs from its source\n",
                         r.id.c_str(), fi, c);
            return {};
          }
        }
      giv::fuzz::RefMesh mesh;
      if (!giv::fuzz::reference_reconstruct(frame_layout[fi], t, ts.n, ts.bits, fr.decoded,
                                            frame_record[fi], &mesh))
        return {};
      uint32_t nv, nt;
      const std::string mh = mesh_md5(mesh, &nv, &nt);
      j += "       {\"frame\": " + std::to_string(fi) + ", \"planes\": [";
      for (int c = 0; c < 3; ++c)
        j += (c ? ", " : "") +
             json_str(ts.tiles ? fr.picture_md5[c] : plane_md5(fr.decoded[c], ts.bits));
      j += "], \"mesh\": " + json_str(mh) + ", \"vertices\": " + std::to_string(nv) +
           ", \"triangles\": " + std::to_string(nt) + "}";
      j += ++k < frames[t].size() ? ",\n" : "\n";
    }
    j += "     ]}";
    j += t + 1 < r.tiers.size() ? ",\n" : "\n";
  }
  j += "  ]\n}\n";
  fs::create_directories(dir);
  if (!write_file(dir / "stream.giv", file) || !write_text(dir / "test.json", j)) return {};
  return file;
}

// Builds one vector; returns the file bytes (empty on failure) and writes test.json.
std::vector<uint8_t> build(const Recipe& r, const fs::path& dir) {
  fmt::SequenceHeader seq;
  uint32_t total = 0;
  for (const SegmentSpec& s : r.segments) total += s.frames;
  seq.frame_count = r.live ? fmt::kUnknownCount : total;
  for (const TierSpec& t : r.tiers) {
    fmt::TierInfo ti;
    ti.grid_size = t.n;
    ti.bit_depth = t.bits;
    if (t.tiles) {
      ti.profile_idc = fmt::kProfileHigh;
      ti.chroma_format = fmt::kChroma420;
      ti.picture_layout = fmt::kPictureLayoutLumaTiles;
    }
    seq.tiers.push_back(ti);
  }
  std::vector<uint8_t> file;
  giv::writer::ContainerWriter w(
      [&](const uint8_t* p, size_t n) { return file.insert(file.end(), p, p + n), true; }, nullptr,
      19);
  if (!w.begin(seq)) return {};
  const float origin = -1.5f, extent = 3.0f;
  std::vector<std::string> layout_md5, record_md5;
  // Per tier: AU bytes in decode order (container md5), and frames for hashing.
  std::vector<Md5> container(r.tiers.size());
  std::vector<uint32_t> au_count(r.tiers.size(), 0);
  std::vector<std::map<uint32_t, Frame>> frames(r.tiers.size());
  std::vector<std::map<uint32_t, fmt::Layout>> layout_of_frame(1);
  std::map<uint32_t, fmt::Layout> frame_layout;
  std::map<uint32_t, fmt::FrameRecord> frame_record;
  uint32_t first = 0, layout_id = 0;
  LayoutKind last_kind = LayoutKind::kDisc;
  for (size_t si = 0; si < r.segments.size(); ++si) {
    const SegmentSpec& ss = r.segments[si];
    if (si == 0 || ss.layout != last_kind) ++layout_id;
    last_kind = ss.layout;
    giv::writer::SegmentData seg;
    seg.header.frame_count = ss.frames;
    seg.header.layout_id = layout_id;
    seg.layout = make_layout(ss.layout, layout_id, r.tiers);
    layout_md5.push_back(Md5::of(giv::writer::ContainerWriter::serialize_layout(seg.layout).data(),
                                 giv::writer::ContainerWriter::serialize_layout(seg.layout).size()));
    for (uint32_t f = 0; f < ss.frames; ++f) {
      fmt::FrameRecord rec;
      rec.layout_id = layout_id;
      rec.origin[0] = rec.origin[1] = rec.origin[2] = origin;
      rec.extent = extent;
      seg.records.push_back(rec);
      frame_record[first + f] = rec;
      frame_layout[first + f] = seg.layout;
    }
    const auto rec_raw = giv::writer::ContainerWriter::serialize_records(seg.records);
    record_md5.push_back(Md5::of(rec_raw.data(), rec_raw.size()));
    seg.access_units.resize(r.tiers.size());
    seg.idr.resize(r.tiers.size());
    seg.frame_of_au.resize(r.tiers.size());
    for (size_t t = 0; t < r.tiers.size(); ++t) {
      const TierSpec& ts = r.tiers[t];
      const uint32_t maxq = (1u << ts.bits) - 1;
      std::vector<giv::enc::PlanarImage> imgs(ss.frames);
      std::vector<const giv::enc::PlanarImage*> ptrs;
      for (uint32_t f = 0; f < ss.frames; ++f) {
        giv::enc::PlanarImage& im = imgs[f];
        im.width = im.height = ts.n;
        for (auto& pl : im.plane) pl.resize(size_t(ts.n) * ts.n);
        for (uint32_t y = 0; y < ts.n; ++y)
          for (uint32_t x = 0; x < ts.n; ++x) {
            double p[3];
            surface(r.shape, double(x) / (ts.n - 1), double(y) / (ts.n - 1), first + f, p);
            for (int c = 0; c < 3; ++c) {
              const double qv = std::round((p[c] - origin) / extent * maxq);
              im.plane[c][size_t(y) * ts.n + x] = uint16_t(std::min<double>(maxq, std::max(0.0, qv)));
            }
          }
        frames[t][first + f].source = im;
        ptrs.push_back(&im);
      }
      giv::enc::H264Options o;
      o.width = o.height = ts.n;
      o.bit_depth = ts.bits;
      o.luma_tiles = ts.tiles;
      o.qp = r.qp;
      o.lossless = r.lossless;
      o.preset = "medium";
      o.threads = 1;
      o.b_frames = r.b_frames;
      std::vector<giv::enc::AccessUnit> aus;
      std::vector<giv::enc::PlanarImage> wrong;  // tiles_coded_n: the images at another size
      if (ts.tiles && r.tiles_coded_n) {
        ptrs.clear();
        wrong.resize(imgs.size());
        for (size_t f = 0; f < imgs.size(); ++f) {
          wrong[f].width = wrong[f].height = r.tiles_coded_n;
          for (int c = 0; c < 3; ++c)
            for (uint32_t y = 0; y < r.tiles_coded_n; ++y)
              for (uint32_t x = 0; x < r.tiles_coded_n; ++x)
                wrong[f].plane[c].push_back(
                    imgs[f].plane[c][size_t(std::min<uint32_t>(y, ts.n - 1)) * ts.n +
                                     std::min<uint32_t>(x, ts.n - 1)]);
          ptrs.push_back(&wrong[f]);
        }
        o.width = o.height = r.tiles_coded_n;
      }
      giv::Status st = giv::enc::encode_gop(o, ptrs, &aus);
      if (!st.is_ok()) {
        std::fprintf(stderr, "%s: H.264: %s\n", r.id.c_str(), st.message().c_str());
        return {};
      }
      std::vector<uint32_t> fidx;
      for (const auto& au : aus) {
        seg.access_units[t].push_back(au.bytes);
        seg.idr[t].push_back(au.idr ? 1 : 0);
        seg.frame_of_au[t].push_back(uint32_t(au.frame));
        container[t].update_u32(first + uint32_t(au.frame));
        container[t].update_u32(uint32_t(au.bytes.size()));
        container[t].update(au.bytes.data(), au.bytes.size());
        fidx.push_back(first + uint32_t(au.frame));
        ++au_count[t];
      }
      if (r.tiles_coded_n) continue;  // a must_reject stream: nothing to hash
      if (!decode_tier(seg.access_units[t], fidx, ts.bits, ts.n, ts.tiles, &frames[t])) {
        std::fprintf(stderr, "%s: libavcodec could not decode tier %zu\n", r.id.c_str(), t);
        return {};
      }
    }
    if (!w.write_segment(seg)) {
      std::fprintf(stderr, "%s: writer: %s\n", r.id.c_str(), w.error().c_str());
      return {};
    }
    first += ss.frames;
  }
  if (!w.finish(!r.live)) {
    std::fprintf(stderr, "%s: writer: %s\n", r.id.c_str(), w.error().c_str());
    return {};
  }
  if (r.tiles_coded_n) return file;
  return emit_vector(r, "giv_conformance_gen " + r.id, file, total, layout_md5, record_md5,
                     au_count, container, frames, frame_layout, frame_record, dir);
}

std::vector<Recipe> recipes() {
  const std::vector<std::string> base = {"container.md", "sequence_header.md", "layout.md",
                                         "frame_records.md", "reconstruction.md"};
  auto spec = [&](std::vector<std::string> extra) {
    std::vector<std::string> s = base;
    s.insert(s.end(), extra.begin(), extra.end());
    return s;
  };
  std::vector<Recipe> v;
  v.push_back({"sphere_64_10bit", "sphere, one tier N=64 at 10 bits, QP 24, 3 frames, meridian cut",
               spec({}), {{64, 10}}, {{3, LayoutKind::kMeridian}}, Shape::kSphere});
  v.push_back({"sphere_32_8bit", "sphere, one tier N=32 at 8 bits, QP 24, 3 frames",
               spec({}), {{32, 8}}, {{3, LayoutKind::kMeridian}}, Shape::kSphere});
  v.push_back({"tiers_64_32", "two tiers (N=64 10-bit, N=32 8-bit) in one file, tier-major VIDU",
               spec({"limits.md"}), {{64, 10}, {32, 8}}, {{2, LayoutKind::kFourFold}},
               Shape::kSphere});
  Recipe ll{"lossless_32_10bit", "lossless H.264 (QP 0): decoded planes equal the source images",
            spec({}), {{32, 10}}, {{2, LayoutKind::kMeridian}}, Shape::kSphere};
  ll.lossless = true;
  v.push_back(ll);
  v.push_back({"layout_change", "two segments with different layouts (meridian, then four-fold)",
               spec({}), {{32, 10}}, {{2, LayoutKind::kMeridian}, {2, LayoutKind::kFourFold}},
               Shape::kSphere});
  v.push_back({"torus_genus1", "genus 1: torus layout a b a' b' (one node, two paths)",
               spec({}), {{32, 10}}, {{2, LayoutKind::kTorus}}, Shape::kTorus});
  v.push_back({"open_disc", "open mesh: one unmated path around the whole perimeter",
               spec({}), {{32, 8}}, {{2, LayoutKind::kDisc}}, Shape::kDisc});
  v.push_back({"segments_3", "three segments of 2 frames with the same layout (one LAYT id)",
               spec({"index.md"}), {{32, 8}},
               {{2, LayoutKind::kMeridian}, {2, LayoutKind::kMeridian}, {2, LayoutKind::kMeridian}},
               Shape::kSphere});
  Recipe live{"live_unknown_length", "live stream: frame_count unknown in SEQH, no INDX/TAIL",
              spec({}), {{32, 8}}, {{2, LayoutKind::kMeridian}, {1, LayoutKind::kMeridian}},
              Shape::kSphere};
  live.live = true;
  v.push_back(live);
  Recipe small{"smallest", "smallest legal stream: N=3, 8 bits, one tier, one frame, no index",
               spec({"limits.md"}), {{3, 8}}, {{1, LayoutKind::kMeridian}}, Shape::kSphere};
  small.live = false;
  v.push_back(small);
  v.push_back({"max_tiers", "largest tier count (8 tiers, N 64..8, mixed bit depths), one frame",
               spec({"limits.md"}),
               {{64, 10}, {56, 8}, {48, 10}, {40, 8}, {32, 10}, {24, 8}, {16, 10}, {8, 8}},
               {{1, LayoutKind::kFourFold}}, Shape::kSphere});
  // Version 1.1: luma tiles (picture_layout 1, spec/video.md).
  v.push_back({"tiles_64", "luma tiles: N=64 as one 192x64 8-bit 4:2:0 High profile luma plane",
               spec({"video.md"}), {{64, 8, true}}, {{3, LayoutKind::kMeridian}}, Shape::kSphere});
  Recipe ladder{"tiles_ladder",
                "tiers 64 (4:4:4 10-bit), 40 and 20 (luma tiles, padded to P=48 and P=32), B-frames, "
                "two segments and layouts",
                spec({"video.md"}),
                {{64, 10}, {40, 8, true}, {20, 8, true}},
                {{4, LayoutKind::kFourFold}, {3, LayoutKind::kMeridian}},
                Shape::kSphere};
  ladder.b_frames = 2;
  v.push_back(ladder);
  Recipe torus{"tiles_torus_genus1", "luma tiles of a torus (N=33: P=48, 15 columns of padding)",
               spec({"video.md"}), {{33, 8, true}}, {{2, LayoutKind::kTorus}}, Shape::kTorus};
  torus.qp = 18;
  v.push_back(torus);
  return v;
}

// ---- must_reject ------------------------------------------------------------------------------

struct ChunkPos {
  uint32_t tag;
  size_t offset, size;  // chunk start, payload size
};

std::vector<ChunkPos> chunks_of(const std::vector<uint8_t>& f) {
  std::vector<ChunkPos> c;
  size_t o = fmt::kFileHeaderSize;
  while (o + fmt::kChunkOverhead <= f.size()) {
    ChunkPos p;
    std::memcpy(&p.tag, &f[o], 4);
    uint32_t s;
    std::memcpy(&s, &f[o + 4], 4);
    p.offset = o;
    p.size = s;
    c.push_back(p);
    o += fmt::kChunkOverhead + s;
  }
  return c;
}

void fix_crc(std::vector<uint8_t>* f, const ChunkPos& c) {
  uint32_t crc = giv::dec::crc32c_update(0, &(*f)[c.offset], 4);
  crc = giv::dec::crc32c_update(crc, &(*f)[c.offset + 8], c.size);
  std::memcpy(&(*f)[c.offset + 8 + c.size], &crc, 4);
}

const ChunkPos* find(const std::vector<ChunkPos>& cs, uint32_t tag, int nth = 0) {
  for (const ChunkPos& c : cs)
    if (c.tag == tag && nth-- == 0) return &c;
  return nullptr;
}

// Replaces a chunk's payload (CRC recomputed).
std::vector<uint8_t> replace_payload(const std::vector<uint8_t>& f, const ChunkPos& c,
                                     const std::vector<uint8_t>& payload) {
  std::vector<uint8_t> o(f.begin(), f.begin() + long(c.offset));
  const auto chunk = giv::writer::ContainerWriter::make_chunk(c.tag, payload.data(), payload.size());
  o.insert(o.end(), chunk.begin(), chunk.end());
  o.insert(o.end(), f.begin() + long(c.offset + fmt::kChunkOverhead + c.size), f.end());
  return o;
}

std::vector<uint8_t> zstd(const std::vector<uint8_t>& raw) {
  std::vector<uint8_t> z(ZSTD_compressBound(raw.size()));
  z.resize(ZSTD_compress(z.data(), z.size(), raw.data(), raw.size(), 19));
  return z;
}

void put32(std::vector<uint8_t>* b, size_t at, uint32_t v) { std::memcpy(&(*b)[at], &v, 4); }

// tiles: a valid luma-tiles stream (version 1.1, one tier); wrong_geometry: id -> a stream whose
// luma-tiles pictures have the wrong size (caught when the picture is handed to the
// reconstruction: layer "video").
bool make_rejects(const std::vector<uint8_t>& base, const std::vector<uint8_t>& tiles,
                  const std::map<std::string, std::vector<uint8_t>>& wrong_geometry,
                  const fs::path& dir) {
  struct Case {
    std::string id, status, layer, what;
    std::vector<uint8_t> bytes;
  };
  std::vector<Case> cases;
  const auto cs = chunks_of(base);
  const ChunkPos* seqh = find(cs, fmt::kTagSequenceHeader);
  const ChunkPos* segm = find(cs, fmt::kTagSegmentHeader);
  const ChunkPos* layt = find(cs, fmt::kTagLayout);
  const ChunkPos* frec = find(cs, fmt::kTagFrameRecords);
  const ChunkPos* vidu = find(cs, fmt::kTagAccessUnit, 1);
  const ChunkPos* indx = find(cs, fmt::kTagIndex);
  const ChunkPos* tail = find(cs, fmt::kTagTail);
  if (!seqh || !segm || !layt || !frec || !vidu || !indx || !tail) return false;
  auto add = [&](std::string id, std::string status, std::string layer, std::string what,
                 std::vector<uint8_t> b) {
    cases.push_back({std::move(id), std::move(status), std::move(layer), std::move(what),
                     std::move(b)});
  };
  auto cut = [&](size_t n) { return std::vector<uint8_t>(base.begin(), base.begin() + long(n)); };
  // Truncation inside every structure (never at a chunk boundary before INDX: that is a valid
  // recording without index).
  add("truncated_empty", "GIV_ERR_TRUNCATED", "container", "empty file", {});
  add("truncated_file_header", "GIV_ERR_TRUNCATED", "container", "5 of the 8 header bytes", cut(5));
  add("truncated_before_seqh", "GIV_ERR_TRUNCATED", "container", "file header only", cut(8));
  const std::pair<const char*, const ChunkPos*> inside[] = {
      {"seqh", seqh}, {"segm", segm}, {"layt", layt}, {"frec", frec}, {"vidu", vidu},
      {"indx", indx}, {"tail", tail}};
  for (const auto& [name, c] : inside) {
    add(std::string("truncated_in_") + name + "_header", "GIV_ERR_TRUNCATED", "container",
        std::string("ends inside the ") + name + " chunk header", cut(c->offset + 5));
    add(std::string("truncated_in_") + name + "_payload", "GIV_ERR_TRUNCATED", "container",
        std::string("ends inside the ") + name + " payload", cut(c->offset + 8 + c->size / 2));
    add(std::string("truncated_in_") + name + "_crc", "GIV_ERR_TRUNCATED", "container",
        std::string("ends inside the ") + name + " CRC", cut(c->offset + 8 + c->size + 2));
  }
  add("truncated_after_indx", "GIV_ERR_TRUNCATED", "container", "INDX without its TAIL",
      cut(tail->offset));
  add("truncated_at_chunk_boundary", "GIV_ERR_TRUNCATED", "container",
      "ends between two VIDU chunks, before all frames of the segment", cut(vidu->offset));
  // CRC mismatches.
  for (const auto& [name, c] : inside) {
    std::vector<uint8_t> b = base;
    b[c->offset + 8 + c->size / 2] ^= 0x10;
    add(std::string("crc_") + name, "GIV_ERR_CORRUPT", "container",
        std::string("one payload bit of ") + name + " flipped, CRC not updated", b);
  }
  // Versions and magic.
  {
    std::vector<uint8_t> b = base;
    b[4] = 2;
    add("version_major_2", "GIV_ERR_UNSUPPORTED", "container", "file header major version 2", b);
    b = base;
    b[0] = 0x88;
    add("bad_magic", "GIV_ERR_CORRUPT", "container", "wrong magic byte", b);
    b = base;
    b[6] = 1;
    add("reserved_file_header", "GIV_ERR_CORRUPT", "container", "file header reserved u16 = 1", b);
  }
  // Reserved fields of SEQH / tier info / SEGM / VIDU (CRC fixed so the field itself is checked).
  auto patched = [&](const ChunkPos* c, size_t at, uint8_t v) {
    std::vector<uint8_t> b = base;
    b[c->offset + 8 + at] = v;
    fix_crc(&b, *c);
    return b;
  };
  add("reserved_seqh", "GIV_ERR_CORRUPT", "metadata", "SEQH reserved u16 = 1", patched(seqh, 14, 1));
  add("reserved_tier_info", "GIV_ERR_CORRUPT", "metadata", "tier info reserved byte = 1",
      patched(seqh, 16 + 5, 1));
  add("reserved_segm", "GIV_ERR_CORRUPT", "metadata", "SEGM reserved u32 = 1", patched(segm, 16, 1));
  add("reserved_vidu", "GIV_ERR_CORRUPT", "metadata", "VIDU reserved u16 = 1", patched(vidu, 2, 1));
  add("quant_mode_1", "GIV_ERR_UNSUPPORTED", "metadata", "SEQH quant_mode 1", patched(seqh, 13, 1));
  add("bit_depth_9", "GIV_ERR_UNSUPPORTED", "metadata", "tier bit_depth 9", patched(seqh, 16 + 2, 9));
  // Oversized dimensions and counts.
  {
    std::vector<uint8_t> b = patched(seqh, 16, 0x01);
    b[seqh->offset + 8 + 17] = 0x10;  // grid_size 0x1001 = 4097
    fix_crc(&b, *seqh);
    add("grid_4097", "GIV_ERR_LIMIT", "metadata", "tier grid_size 4097 > 4096", b);
    b = patched(seqh, 16, 2);
    b[seqh->offset + 8 + 17] = 0;
    fix_crc(&b, *seqh);
    add("grid_2", "GIV_ERR_CORRUPT", "metadata", "tier grid_size 2 < 3", b);
    b = base;
    put32(&b, seqh->offset + 8 + 8, 1u << 23);
    fix_crc(&b, *seqh);
    add("frame_count_above_max_frames", "GIV_ERR_LIMIT", "metadata",
        "SEQH frame_count 2^23 > max_frames (2^22 default)", b);
    add("tier_count_9", "GIV_ERR_LIMIT", "metadata", "SEQH tier_count 9 > 8", patched(seqh, 12, 9));
  }
  // Zstd metadata that expands past the limits.
  {
    std::vector<uint8_t> p(base.begin() + long(layt->offset + 8),
                           base.begin() + long(layt->offset + 8 + layt->size));
    put32(&p, 4, 64u << 20);
    add("layt_raw_size_64mib", "GIV_ERR_LIMIT", "metadata",
        "LAYT raw_size 64 MiB > max_metadata_size (16 MiB default)", replace_payload(base, *layt, p));
    // A zstd frame that decodes to 16 bytes more than raw_size says.
    uint32_t raw_size;
    std::memcpy(&raw_size, &p[4], 4);
    std::vector<uint8_t> raw;
    {
      std::memcpy(&raw_size, &base[layt->offset + 8 + 4], 4);
      raw.resize(raw_size);
      ZSTD_decompress(raw.data(), raw.size(), &base[layt->offset + 16], layt->size - 8);
    }
    std::vector<uint8_t> bigger = raw;
    bigger.resize(raw.size() + 16, 0);
    std::vector<uint8_t> q(p.begin(), p.begin() + 8);
    put32(&q, 4, raw_size);
    const auto z = zstd(bigger);
    q.insert(q.end(), z.begin(), z.end());
    add("layt_zstd_expands", "GIV_ERR_CORRUPT", "metadata",
        "LAYT zstd frame decodes to more than raw_size", replace_payload(base, *layt, q));
    // A zstd bomb: FREC raw_size is right (frame_count * 24) but the frame holds 64 MiB of zeros;
    // the decoder must stop at raw_size without allocating the rest.
    std::vector<uint8_t> zeros(64u << 20, 0);
    const auto zb = zstd(zeros);
    std::vector<uint8_t> fp(base.begin() + long(frec->offset + 8),
                            base.begin() + long(frec->offset + 12));
    fp.insert(fp.end(), zb.begin(), zb.end());
    add("frec_zstd_bomb", "GIV_ERR_CORRUPT", "metadata",
        "FREC zstd frame expands to 64 MiB, raw_size says 72 bytes", replace_payload(base, *frec, fp));
    // Counts inconsistent with the bytes.
    std::vector<uint8_t> body = raw;
    body[4] = 0xff;  // path_count = 0x..ff: more paths than the body holds
    body[5] = 0x7f;
    std::vector<uint8_t> r2(p.begin(), p.begin() + 8);
    put32(&r2, 4, uint32_t(body.size()));
    const auto z2 = zstd(body);
    r2.insert(r2.end(), z2.begin(), z2.end());
    add("layt_path_count_overrun", "GIV_ERR_CORRUPT", "metadata",
        "layout path_count larger than the body", replace_payload(base, *layt, r2));
    std::vector<uint8_t> f2(base.begin() + long(frec->offset + 8),
                            base.begin() + long(frec->offset + 8 + frec->size));
    put32(&f2, 0, 24 * 2);  // the base has 3 frames
    add("frec_raw_size_mismatch", "GIV_ERR_CORRUPT", "metadata",
        "FREC raw_size not frame_count * 24", replace_payload(base, *frec, f2));
    std::vector<uint8_t> s2 = patched(segm, 8, 0);  // frame_count 0 in SEGM
    add("segm_frame_count_0", "GIV_ERR_CORRUPT", "metadata", "SEGM frame_count 0", s2);
    std::vector<uint8_t> i2(base.begin() + long(indx->offset + 8),
                            base.begin() + long(indx->offset + 8 + indx->size));
    put32(&i2, 0, 1000);
    add("indx_segment_count_overrun", "GIV_ERR_CORRUPT", "metadata",
        "INDX segment_count larger than the payload", replace_payload(base, *indx, i2));
  }
  // Chunk lengths that overrun their parent (the file) or the limits.
  {
    std::vector<uint8_t> b = base;
    put32(&b, layt->offset + 4, uint32_t(base.size()));
    add("layt_size_overruns_file", "GIV_ERR_TRUNCATED", "container",
        "LAYT size field larger than the rest of the file", b);
    b = base;
    put32(&b, vidu->offset + 4, 0x7fffffffu);
    add("vidu_size_above_format_limit", "GIV_ERR_LIMIT", "container",
        "VIDU size 2^31-1 > 256 MiB format limit", b);
    b = base;
    put32(&b, segm->offset + 4, 12);
    add("segm_size_short", "GIV_ERR_CORRUPT", "container",
        "SEGM size 12 (payload must be 20 bytes); CRC then mismatches too", b);
    b = base;
    b[layt->offset] = 'Q';
    fix_crc(&b, *layt);
    add("unknown_critical_chunk", "GIV_ERR_UNSUPPORTED", "container",
        "unknown critical tag QAYT in place of LAYT", b);
  }
  // Luma tiles (version 1.1): tier profiles that are not defined, the field in a 1.0 file, and
  // pictures of the wrong tile geometry.
  if (!tiles.empty()) {
    const auto tcs = chunks_of(tiles);
    const ChunkPos* tseqh = find(tcs, fmt::kTagSequenceHeader);
    if (!tseqh) return false;
    auto tpatched = [&](size_t at, uint8_t v) {
      std::vector<uint8_t> b = tiles;
      b[tseqh->offset + 8 + at] = v;
      fix_crc(&b, *tseqh);
      return b;
    };
    add("tiles_bit_depth_10", "GIV_ERR_UNSUPPORTED", "metadata",
        "luma tiles tier (profile 100, 4:2:0, layout 1) with bit_depth 10", tpatched(16 + 2, 10));
    add("tiles_profile_244", "GIV_ERR_UNSUPPORTED", "metadata",
        "profile_idc 244 with chroma_format 1 and picture_layout 1", tpatched(16 + 3, 244));
    add("tiles_chroma_444", "GIV_ERR_UNSUPPORTED", "metadata",
        "profile_idc 100 with chroma_format 3 and picture_layout 1", tpatched(16 + 4, 3));
    add("tiles_picture_layout_0", "GIV_ERR_UNSUPPORTED", "metadata",
        "profile_idc 100 and chroma_format 1 with picture_layout 0 (planes)", tpatched(16 + 5, 0));
    add("tiles_picture_layout_2", "GIV_ERR_UNSUPPORTED", "metadata", "picture_layout 2",
        tpatched(16 + 5, 2));
    add("tiles_reserved", "GIV_ERR_CORRUPT", "metadata",
        "luma tiles tier, reserved u16 after picture_layout = 1", tpatched(16 + 6, 1));
    std::vector<uint8_t> b = tiles;
    b[5] = 0;
    add("tiles_in_version_1_0", "GIV_ERR_UNSUPPORTED", "metadata",
        "a luma tiles tier in a file of version 1.0 (profile_idc 100 is not defined there)", b);
  }
  for (const auto& [id, bytes] : wrong_geometry)
    add(id, "GIV_ERR_INVALID_ARG", "video",
        "luma tiles tier N=40 (3P x P = 144x48) whose H.264 pictures are " +
            std::string(id == "tiles_geometry_small" ? "96x32 (coded for N=24)"
                                                     : "192x64 (coded for N=56)") +
            ": giv_decoder_reconstruct refuses the picture",
        bytes);
  fs::create_directories(dir);
  std::string j = "{\n  \"base\": \"sphere_32_8bit\",\n  \"cases\": [\n";
  for (size_t i = 0; i < cases.size(); ++i) {
    if (!write_file(dir / (cases[i].id + ".giv"), cases[i].bytes)) return false;
    j += "    {\"id\": " + json_str(cases[i].id) + ", \"status\": " + json_str(cases[i].status) +
         ", \"layer\": " + json_str(cases[i].layer) + ", \"what\": " + json_str(cases[i].what) +
         "}";
    j += i + 1 < cases.size() ? ",\n" : "\n";
  }
  j += "  ]\n}\n";
  return write_text(dir / "expected.json", j);
}


// ---- Descriptor of an existing stream (encoder-made vectors) -------------------------------------
// Parses the file with its own minimal reader (libzstd for the metadata, libavcodec for the video,
// mesh_reference.h for the meshes): nothing here goes through libdec's parsers.

uint32_t rd32(const uint8_t* p) { return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24; }
uint16_t rd16(const uint8_t* p) { return uint16_t(p[0] | p[1] << 8); }

bool parse_layout_raw(const std::vector<uint8_t>& b, uint32_t id, fmt::Layout* l) {
  if (b.size() < 8) return false;
  l->id = id;
  l->genus = b[0];
  l->node_count = rd16(&b[2]);
  const uint32_t paths = rd16(&b[4]), tiers = b[6];
  size_t o = 8;
  for (uint32_t i = 0; i < paths; ++i, o += 4) {
    if (o + 4 > b.size()) return false;
    l->paths.push_back({rd16(&b[o]), rd16(&b[o + 2])});
  }
  for (uint32_t t = 0; t < tiers; ++t) {
    if (o + 4 > b.size()) return false;
    fmt::TierLayout tl;
    tl.grid_size = rd16(&b[o]);
    const uint32_t segs = rd16(&b[o + 2]);
    o += 4;
    for (uint32_t i = 0; i < segs; ++i, o += 12) {
      if (o + 12 > b.size()) return false;
      fmt::LayoutSegment sg;
      sg.start = rd32(&b[o]);
      sg.length = rd32(&b[o + 4]);
      sg.path = rd16(&b[o + 8]);
      sg.reversed = b[o + 10] & 1;
      tl.segments.push_back(sg);
    }
    l->tiers.push_back(tl);
  }
  return o == b.size();
}

bool unzstd(const uint8_t* p, size_t n, size_t raw_size, std::vector<uint8_t>* out) {
  out->resize(raw_size);
  const size_t r = ZSTD_decompress(out->data(), raw_size, p, n);
  return !ZSTD_isError(r) && r == raw_size;
}

int describe(int argc, char** argv) {
  // --describe STREAM OUTDIR ID DESCRIPTION SPEC,SPEC RECIPE [lossless]
  if (argc < 8) return 2;
  const std::string stream = argv[2], id = argv[4];
  const fs::path dir = fs::path(argv[3]) / "vectors" / id;
  std::vector<uint8_t> file;
  {
    FILE* f = std::fopen(stream.c_str(), "rb");
    if (!f) return 1;
    uint8_t buf[65536];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) file.insert(file.end(), buf, buf + n);
    std::fclose(f);
  }
  Recipe r;
  r.id = id;
  r.description = argv[5];
  for (size_t a = 0, b; a < std::strlen(argv[6]); a = b + 1) {
    const std::string sp = argv[6];
    b = sp.find(',', a);
    if (b == std::string::npos) b = sp.size();
    r.spec.push_back(sp.substr(a, b - a));
  }
  r.lossless = argc > 8 && std::string(argv[8]) == "lossless";
  std::vector<std::string> layout_md5, record_md5;
  std::map<uint32_t, fmt::Layout> layouts, frame_layout;
  std::map<uint32_t, fmt::FrameRecord> frame_record;
  std::vector<std::vector<std::vector<uint8_t>>> aus;
  std::vector<std::vector<uint32_t>> au_frames;
  uint32_t total = 0, seg_first = 0, seg_frames = 0, seg_layout = 0;
  size_t o = fmt::kFileHeaderSize;
  while (o + fmt::kChunkOverhead <= file.size()) {
    const uint32_t tag = rd32(&file[o]), size = rd32(&file[o + 4]);
    const uint8_t* p = &file[o + 8];
    if (o + fmt::kChunkOverhead + size > file.size()) return 1;
    if (tag == fmt::kTagSequenceHeader) {
      total = rd32(p + 8);
      r.live = total == fmt::kUnknownCount;
      for (uint32_t t = 0; t < p[12]; ++t)
        r.tiers.push_back({rd16(p + 16 + 8 * t), p[18 + 8 * t], p[21 + 8 * t] == 1});
      aus.resize(r.tiers.size());
      au_frames.resize(r.tiers.size());
    } else if (tag == fmt::kTagSegmentHeader) {
      seg_first = rd32(p + 4);
      seg_frames = rd32(p + 8);
      seg_layout = rd32(p + 12);
      r.segments.push_back({seg_frames, LayoutKind::kMeridian});
    } else if (tag == fmt::kTagLayout) {
      std::vector<uint8_t> raw;
      fmt::Layout l;
      if (!unzstd(p + 8, size - 8, rd32(p + 4), &raw) || !parse_layout_raw(raw, rd32(p), &l)) return 1;
      layout_md5.push_back(Md5::of(raw.data(), raw.size()));
      layouts[l.id] = l;
    } else if (tag == fmt::kTagFrameRecords) {
      std::vector<uint8_t> raw;
      if (!unzstd(p + 4, size - 4, rd32(p), &raw) || raw.size() != size_t(seg_frames) * 24) return 1;
      record_md5.push_back(Md5::of(raw.data(), raw.size()));
      for (uint32_t f = 0; f < seg_frames; ++f) {
        fmt::FrameRecord rec;
        const uint8_t* q = &raw[size_t(f) * 24];
        rec.layout_id = rd32(q);
        rec.flags = rd32(q + 4);
        for (int c = 0; c < 4; ++c) {
          const uint32_t bits = rd32(q + 8 + 4 * c);
          float v;
          std::memcpy(&v, &bits, 4);
          (c < 3 ? rec.origin[c] : rec.extent) = v;
        }
        frame_record[seg_first + f] = rec;
        frame_layout[seg_first + f] = layouts[seg_layout];
      }
    } else if (tag == fmt::kTagAccessUnit) {
      const uint8_t t = p[0];
      if (t >= aus.size()) return 1;
      aus[t].emplace_back(p + 8, p + size);
      au_frames[t].push_back(rd32(p + 4));
    }
    o += fmt::kChunkOverhead + size;
  }
  if (r.live) total = uint32_t(frame_record.size());
  std::vector<Md5> container(r.tiers.size());
  std::vector<uint32_t> au_count(r.tiers.size());
  std::vector<std::map<uint32_t, Frame>> frames(r.tiers.size());
  for (size_t t = 0; t < r.tiers.size(); ++t) {
    for (size_t i = 0; i < aus[t].size(); ++i) {
      container[t].update_u32(au_frames[t][i]);
      container[t].update_u32(uint32_t(aus[t][i].size()));
      container[t].update(aus[t][i].data(), aus[t][i].size());
    }
    au_count[t] = uint32_t(aus[t].size());
    if (!decode_tier(aus[t], au_frames[t], r.tiers[t].bits, r.tiers[t].n, r.tiers[t].tiles,
                     &frames[t]))
      return 1;
  }
  const auto out = emit_vector(r, argv[7], file, total, layout_md5, record_md5, au_count, container,
                               frames, frame_layout, frame_record, dir);
  if (out.empty()) return 1;
  std::printf("%-22s %7zu bytes\n", id.c_str(), out.size());
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: giv_conformance_gen OUTDIR [ID...]\n");
    return 2;
  }
  if (std::string(argv[1]) == "--describe") return describe(argc, argv);
  const fs::path out = argv[1];
  std::vector<uint8_t> base, tiles;
  int failures = 0;
  for (const Recipe& r : recipes()) {
    bool wanted = argc == 2;
    for (int i = 2; i < argc; ++i) wanted |= r.id == argv[i] || std::string(argv[i]) == "must_reject";
    if (!wanted) continue;
    const auto bytes = build(r, out / "vectors" / r.id);
    if (bytes.empty()) {
      std::fprintf(stderr, "FAILED %s\n", r.id.c_str());
      ++failures;
      continue;
    }
    std::printf("%-22s %7zu bytes\n", r.id.c_str(), bytes.size());
    if (r.id == "sphere_32_8bit") base = bytes;
    if (r.id == "tiles_64") tiles = bytes;
  }
  // Wrong tile geometry: a tier of N=40 (P=48) whose pictures are coded for another P.
  std::map<std::string, std::vector<uint8_t>> wrong;
  for (const auto& [id, coded] : {std::pair<std::string, uint16_t>{"tiles_geometry_small", 24},
                                  std::pair<std::string, uint16_t>{"tiles_geometry_large", 56}}) {
    Recipe g{id, "", {}, {{40, 8, true}}, {{2, LayoutKind::kMeridian}}, Shape::kSphere};
    g.tiles_coded_n = coded;
    wrong[id] = build(g, out / "unused");
    if (wrong[id].empty()) ++failures;
  }
  if (!base.empty() && !make_rejects(base, tiles, wrong, out / "must_reject")) {
    std::fprintf(stderr, "FAILED must_reject\n");
    ++failures;
  }
  return failures ? 1 : 0;
}
