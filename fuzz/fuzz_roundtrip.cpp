// Fuzz target (6): encoder -> decoder round trip on small synthetic meshes.
// Input: shape u8 | grid u8 | depth/rate u8 | frames u8 | displacement bytes.
// Shapes: a displaced octahedral sphere (genus 0), a displaced torus (genus 1), or frames of the
// built-in synthetic performer (genus 0 / 1). Checks:
//   - determinism: encoding twice, and with 1 or 2 threads, gives byte-identical files;
//   - the decoder (libdec + giv_dec_avcodec) accepts the file and returns every frame;
//   - each mesh indexes only its own vertices and is closed and consistently oriented (every
//     directed edge once, its opposite once) with V - E + F = 2 - 2 * genus;
//   - every decoded vertex lies within a tolerance of the input surface (point-triangle distance).
// The encoder is not hardened against hostile input (SECURITY.md): a rejected input is fine, a
// crash, a non-deterministic file or a bad round trip is not.
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "fuzz_common.h"
#include "giv/encoder.hpp"
#include "giv_dec_avcodec.h"
#include "synth.hpp"

namespace {

using giv::enc::TriMesh;
using V3 = Eigen::Vector3d;

TriMesh sphere(int level, giv::fuzz::Params* p) {
  TriMesh m;
  m.V = {V3(1, 0, 0), V3(-1, 0, 0), V3(0, 1, 0), V3(0, -1, 0), V3(0, 0, 1), V3(0, 0, -1)};
  m.F = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      m.V.push_back((m.V[a] + m.V[b]).normalized());
      return mid[key] = int(m.V.size()) - 1;
    };
    std::vector<std::array<int, 3>> f;
    for (const auto& t : m.F) {
      const int a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      f.push_back({t[0], a, c});
      f.push_back({t[1], b, a});
      f.push_back({t[2], c, b});
      f.push_back({a, b, c});
    }
    m.F = f;
  }
  for (V3& v : m.V) v *= 1.0 + 0.15 * (p->u8() / 255.0);  // radial bumps from the input
  return m;
}

TriMesh torus(int nu, int nv, giv::fuzz::Params* p) {
  TriMesh m;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double a = 2 * M_PI * i / nu, b = 2 * M_PI * j / nv;
      const double r = 0.4 * (1.0 + 0.2 * (p->u8() / 255.0));
      m.V.push_back(V3((1 + r * std::cos(b)) * std::cos(a), (1 + r * std::cos(b)) * std::sin(a),
                       r * std::sin(b)));
    }
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const int a = i * nv + j, b = ((i + 1) % nu) * nv + j, c = ((i + 1) % nu) * nv + (j + 1) % nv,
                d = i * nv + (j + 1) % nv;
      m.F.push_back({a, b, c});
      m.F.push_back({a, c, d});
    }
  return m;
}

double point_triangle(const V3& p, const V3& a, const V3& b, const V3& c) {
  // Closest point on a triangle (Ericson, Real-Time Collision Detection 5.1.5).
  const V3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const V3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
  const V3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  const double den = 1 / (va + vb + vc);
  return (p - (a + ab * (vb * den) + ac * (vc * den))).norm();
}

bool encode(const std::vector<TriMesh>& frames, giv::EncoderOptions o, int threads,
            std::vector<uint8_t>* out, std::string* err) {
  o.threads = threads;
  out->clear();
  auto enc = giv::Encoder::create(
      o, [out](const uint8_t* p, size_t n) { return out->insert(out->end(), p, p + n), true; });
  if (!enc.is_ok()) return *err = enc.status().message(), false;
  for (size_t i = 0; i < frames.size(); ++i) {
    giv::Status st = enc.value()->add_frame(frames[i], "frame" + std::to_string(i));
    if (!st.is_ok()) return *err = st.message(), false;
  }
  giv::Status st = enc.value()->finish();
  if (!st.is_ok()) return *err = st.message(), false;
  return true;
}

void check_mesh(const giv_avc_mesh& m, const TriMesh& in, int genus, double tol, uint32_t n) {
  FUZZ_CHECK(m.vertex_count <= n * n && m.triangle_count <= 2 * (n - 1) * (n - 1), "mesh size");
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (uint32_t t = 0; t < m.triangle_count; ++t)
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = m.indices[3 * t + e], b = m.indices[3 * t + (e + 1) % 3];
      FUZZ_CHECK(a < m.vertex_count && b < m.vertex_count, "index out of range");
      FUZZ_CHECK(++directed[std::make_pair(a, b)] == 1, "frame %u: directed edge %u-%u twice", m.frame, a, b);
    }
  for (const auto& [e, c] : directed)
    FUZZ_CHECK(directed.count(std::make_pair(e.second, e.first)), "frame %u: open edge %u-%u", m.frame, e.first,
               e.second);
  const long chi = long(m.vertex_count) - long(directed.size() / 2) + long(m.triangle_count);
  FUZZ_CHECK(chi == 2 - 2 * genus, "frame %u: V - E + F = %ld, genus %d", m.frame, chi, genus);
  // Distance to the input surface for up to 96 vertices spread over the mesh (brute force over the
  // input triangles: every vertex would take minutes under ASan on the performer).
  double worst = 0;
  const uint32_t stride = m.vertex_count > 96 ? m.vertex_count / 96 : 1;
  for (uint32_t v = 0; v < m.vertex_count; v += stride) {
    const V3 p(m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]);
    double best = 1e300;
    for (const auto& f : in.F) best = std::min(best, point_triangle(p, in.V[f[0]], in.V[f[1]], in.V[f[2]]));
    worst = std::max(worst, best);
  }
  if (std::getenv("GIV_FUZZ_VERBOSE"))
    std::fprintf(stderr, "frame %u: %u vertices, worst distance %.5f (tolerance %.5f)\n", m.frame,
                 m.vertex_count, worst, tol);
  FUZZ_CHECK(worst <= tol, "frame %u: vertex %.5f from the input surface (tolerance %.5f)", m.frame,
             worst, tol);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  giv::fuzz::Params p(data, size);
  const uint8_t shape = p.u8() % 4;
  static const int kGrids[4] = {16, 24, 32, 48};
  const int n = kGrids[p.u8() % 4];
  const uint8_t rate = p.u8();
  const int frame_count = 1 + p.u8() % 3;
  const int genus = (shape == 1 || shape == 3) ? 1 : 0;
  std::vector<TriMesh> frames;
  for (int f = 0; f < frame_count; ++f) {
    if (shape == 0) frames.push_back(sphere(2 + (rate >> 7), &p));
    else if (shape == 1) frames.push_back(torus(24, 12, &p));
    else {
      giv::enc::SynthOptions so;
      so.frames = frame_count;
      so.seed = 1 + (rate >> 4);
      so.genus = genus;
      so.resolution = 48;
      frames.push_back(giv::enc::synth_frame(so, f));
    }
  }
  giv::EncoderOptions o;
  o.tiers = {n, n / 2};
  o.bit_depth = (rate & 1) ? 8 : 10;
  o.lossless = (rate & 6) == 0;
  o.qp = 10 + 4 * ((rate >> 1) & 3);
  o.gop = 2;
  o.preset = "ultrafast";
  std::vector<uint8_t> a, b, c;
  std::string err;
  static const bool verbose = std::getenv("GIV_FUZZ_VERBOSE") != nullptr;
  if (!encode(frames, o, 1, &a, &err)) {  // rejected input: allowed
    if (verbose) std::fprintf(stderr, "encoder rejected the input: %s\n", err.c_str());
    return 0;
  }
  FUZZ_CHECK(encode(frames, o, 1, &b, &err) && a == b, "encoding twice differs");
  FUZZ_CHECK(encode(frames, o, 2, &c, &err) && a == c, "1 and 2 threads differ");

  V3 lo = frames[0].V[0], hi = lo;
  for (const TriMesh& m : frames)
    for (const V3& v : m.V) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const double diag = (hi - lo).norm();
  for (uint32_t tier = 0; tier < o.tiers.size(); ++tier) {
    const uint32_t tn = uint32_t(o.tiers[tier]);
    // Quantization step plus H.264 error and the sampling of a curved surface by a grid.
    const double step = diag / ((1 << o.bit_depth) - 1);
    const double tol = 0.004 * diag * 32.0 / tn + (o.lossless ? 1.5 : 1.0 + o.qp / 4.0) * step;
    giv_avc_file* file = nullptr;
    giv_status st = giv_avc_file_open_memory(a.data(), a.size(), tier, nullptr, &file);
    FUZZ_CHECK(st == GIV_OK, "decoder rejects the encoder's file: %s %s", giv_status_name(st),
               giv_avc_open_error());
    int got = 0;
    giv_avc_mesh m;
    while ((st = giv_avc_file_next(file, &m)) == GIV_OK) {
      FUZZ_CHECK(m.frame == uint32_t(got), "frame %u out of order", m.frame);
      check_mesh(m, frames[size_t(got)], genus, tol, tn);
      ++got;
    }
    FUZZ_CHECK(st == GIV_END_OF_STREAM, "decode: %s %s", giv_status_name(st),
               giv_avc_file_error(file));
    FUZZ_CHECK(got == frame_count, "%d of %d frames", got, frame_count);
    giv_avc_file_close(&file);
  }
  return 0;
}
