#include "mesh_render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

namespace giv::bench {
namespace {

using metrics::Vec3;

uint32_t crc32(const uint8_t* d, size_t n, uint32_t c = 0) {
  static uint32_t table[256];
  static bool init = false;
  if (!init) {
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t k = i;
      for (int j = 0; j < 8; ++j) k = (k & 1) ? 0xedb88320u ^ (k >> 1) : k >> 1;
      table[i] = k;
    }
    init = true;
  }
  c = ~c;
  for (size_t i = 0; i < n; ++i) c = table[(c ^ d[i]) & 0xff] ^ (c >> 8);
  return ~c;
}

void put32(std::vector<uint8_t>* out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out->push_back(uint8_t(v >> s));
}

void chunk(std::vector<uint8_t>* out, const char type[4], const std::vector<uint8_t>& data) {
  put32(out, uint32_t(data.size()));
  const size_t start = out->size();
  out->insert(out->end(), type, type + 4);
  out->insert(out->end(), data.begin(), data.end());
  put32(out, crc32(out->data() + start, out->size() - start));
}

// Bits into bytes, least significant first (deflate's order).
struct BitWriter {
  std::vector<uint8_t>* out;
  uint32_t acc = 0;
  int n = 0;
  void bits(uint32_t v, int count) {  // v's low `count` bits, LSB first
    for (int i = 0; i < count; ++i) {
      acc |= ((v >> i) & 1u) << n;
      if (++n == 8) out->push_back(uint8_t(acc)), acc = 0, n = 0;
    }
  }
  void code(uint32_t c, int len) {  // a Huffman code, MSB first
    for (int i = len - 1; i >= 0; --i) bits((c >> i) & 1u, 1);
  }
  void flush() {
    if (n > 0) out->push_back(uint8_t(acc)), acc = 0, n = 0;
  }
};

void literal_length(BitWriter* w, int v) {  // fixed Huffman code of literal/length symbol v
  if (v < 144) {
    w->code(0x30 + v, 8);
  } else if (v < 256) {
    w->code(0x190 + (v - 144), 9);
  } else if (v < 280) {
    w->code(v - 256, 7);
  } else {
    w->code(0xc0 + (v - 280), 8);
  }
}

// One fixed-Huffman deflate block whose only matches repeat the previous pixel (distance 3):
// the white background and flat-shaded triangles are runs of it, enough to keep the renders
// small without a compression library.
void deflate_fixed(const std::vector<uint8_t>& raw, std::vector<uint8_t>* out) {
  static const int base[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                               31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
  static const int extra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
  BitWriter w{out};
  w.bits(1, 1);  // final block
  w.bits(1, 2);  // fixed Huffman codes
  size_t i = 0;
  while (i < raw.size()) {
    size_t k = 0;
    if (i >= 3)
      while (i + k < raw.size() && k < 258 && raw[i + k] == raw[i + k - 3]) ++k;
    if (k < 3) {
      literal_length(&w, raw[i]);
      ++i;
      continue;
    }
    int c = 28;
    while (base[c] > int(k)) --c;
    literal_length(&w, 257 + c);
    w.bits(uint32_t(int(k) - base[c]), extra[c]);
    w.code(2, 5);  // distance code 2 = distance 3, no extra bits
    i += k;
  }
  literal_length(&w, 256);  // end of block
  w.flush();
}

}  // namespace

Camera fit_camera(const metrics::Mesh& m, const View& v) {
  Camera c;
  c.width = v.width, c.height = v.height;
  const double az = v.azimuth_deg * M_PI / 180, el = v.elevation_deg * M_PI / 180;
  // View axes: x right, y up, z towards the viewer. World y is up (meshes of people stand on y).
  const double ca = std::cos(az), sa = std::sin(az), ce = std::cos(el), se = std::sin(el);
  const double r[3][3] = {{ca, 0, -sa}, {-sa * se, ce, -ca * se}, {sa * ce, se, ca * ce}};
  std::copy(&r[0][0], &r[0][0] + 9, &c.rot[0][0]);
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const Vec3& p : m.V)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  for (int k = 0; k < 3; ++k) c.center[k] = m.V.empty() ? 0 : (lo[k] + hi[k]) / 2;
  // Fit the projected extent of the vertices with a 5% margin.
  double ex = 0, ey = 0;
  for (const Vec3& p : m.V) {
    const double d[3] = {p[0] - c.center[0], p[1] - c.center[1], p[2] - c.center[2]};
    ex = std::max(ex, std::fabs(r[0][0] * d[0] + r[0][1] * d[1] + r[0][2] * d[2]));
    ey = std::max(ey, std::fabs(r[1][0] * d[0] + r[1][1] * d[1] + r[1][2] * d[2]));
  }
  const double sx = ex > 0 ? 0.45 * v.width / ex : 1, sy = ey > 0 ? 0.45 * v.height / ey : 1;
  c.scale = std::min(sx, sy);
  return c;
}

Image render(const metrics::Mesh& m, const Camera& c) {
  Image img;
  img.width = c.width, img.height = c.height;
  img.rgb.assign(size_t(c.width) * c.height * 3, 255);
  std::vector<double> depth(size_t(c.width) * c.height, -std::numeric_limits<double>::infinity());
  std::vector<int8_t> side(size_t(c.width) * c.height, 0);
  std::vector<std::array<double, 3>> s(m.V.size());  // screen x, y (pixels), view z
  for (size_t i = 0; i < m.V.size(); ++i) {
    const double d[3] = {m.V[i][0] - c.center[0], m.V[i][1] - c.center[1], m.V[i][2] - c.center[2]};
    double v[3];
    for (int k = 0; k < 3; ++k) v[k] = c.rot[k][0] * d[0] + c.rot[k][1] * d[1] + c.rot[k][2] * d[2];
    s[i] = {c.width / 2.0 + c.scale * v[0], c.height / 2.0 - c.scale * v[1], v[2]};
  }
  // Light from the viewer's upper left, in view space.
  const double L[3] = {-0.35, 0.5, 0.79};
  for (const auto& f : m.F) {
    const auto &a = s[f[0]], &b = s[f[1]], &q = s[f[2]];
    // View-space normal from the world normal.
    const Vec3 &A = m.V[f[0]], &B = m.V[f[1]], &C = m.V[f[2]];
    const double e1[3] = {B[0] - A[0], B[1] - A[1], B[2] - A[2]},
                 e2[3] = {C[0] - A[0], C[1] - A[1], C[2] - A[2]};
    const double nw[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                          e1[0] * e2[1] - e1[1] * e2[0]};
    double n[3];
    for (int k = 0; k < 3; ++k)
      n[k] = c.rot[k][0] * nw[0] + c.rot[k][1] * nw[1] + c.rot[k][2] * nw[2];
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0)) continue;
    for (double& x : n) x /= len;
    const bool front = n[2] >= 0;
    const double lambert = std::fabs(n[0] * L[0] + n[1] * L[1] + n[2] * L[2]);
    const double shade = 0.18 + 0.82 * lambert;
    uint8_t col[3];
    if (front) {
      col[0] = uint8_t(std::lround(205 * shade)), col[1] = uint8_t(std::lround(200 * shade));
      col[2] = uint8_t(std::lround(190 * shade));
    } else {
      col[0] = uint8_t(std::lround(255 * shade)), col[1] = uint8_t(std::lround(40 * shade));
      col[2] = uint8_t(std::lround(40 * shade));
    }
    // Edge functions over the pixel centres of the bounding box.
    const double area = (b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0]);
    if (area == 0) continue;
    const int x0 = std::max(0, int(std::floor(std::min({a[0], b[0], q[0]}))));
    const int x1 = std::min(c.width - 1, int(std::ceil(std::max({a[0], b[0], q[0]}))));
    const int y0 = std::max(0, int(std::floor(std::min({a[1], b[1], q[1]}))));
    const int y1 = std::min(c.height - 1, int(std::ceil(std::max({a[1], b[1], q[1]}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        const double w0 = ((b[0] - px) * (q[1] - py) - (b[1] - py) * (q[0] - px)) / area;
        const double w1 = ((q[0] - px) * (a[1] - py) - (q[1] - py) * (a[0] - px)) / area;
        const double w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double z = w0 * a[2] + w1 * b[2] + w2 * q[2];
        const size_t p = size_t(y) * c.width + x;
        if (z <= depth[p]) continue;
        depth[p] = z;
        side[p] = front ? 1 : -1;
        std::copy(col, col + 3, &img.rgb[3 * p]);
      }
  }
  for (int8_t v : side) img.front_pixels += v > 0, img.back_pixels += v < 0;
  return img;
}

Image side_by_side(const std::vector<Image>& panels) {
  Image out;
  if (panels.empty()) return out;
  const int gap = 4;
  out.height = panels[0].height;
  for (const Image& p : panels) out.width += p.width;
  out.width += gap * int(panels.size() - 1);
  out.rgb.assign(size_t(out.width) * out.height * 3, 255);
  int x = 0;
  for (const Image& p : panels) {
    for (int y = 0; y < std::min(p.height, out.height); ++y)
      std::copy(&p.rgb[size_t(y) * p.width * 3], &p.rgb[size_t(y) * p.width * 3] + p.width * 3,
                &out.rgb[(size_t(y) * out.width + x) * 3]);
    x += p.width + gap;
    out.front_pixels += p.front_pixels, out.back_pixels += p.back_pixels;
  }
  return out;
}

bool write_png(const std::string& path, const Image& img) {
  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<uint8_t> ihdr;
  put32(&ihdr, uint32_t(img.width));
  put32(&ihdr, uint32_t(img.height));
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // 8 bits, RGB, deflate, adaptive filter, no interlace
  chunk(&png, "IHDR", ihdr);
  // Raw scanlines, each with filter byte 0.
  std::vector<uint8_t> raw;
  raw.reserve(size_t(img.height) * (img.width * 3 + 1));
  for (int y = 0; y < img.height; ++y) {
    raw.push_back(0);
    raw.insert(raw.end(), &img.rgb[size_t(y) * img.width * 3],
               &img.rgb[size_t(y) * img.width * 3] + img.width * 3);
  }
  // zlib: header (deflate, 32K window, no dictionary), one fixed-Huffman block, Adler-32.
  std::vector<uint8_t> z = {0x78, 0x01};
  deflate_fixed(raw, &z);
  uint32_t s1 = 1, s2 = 0;
  for (uint8_t b : raw) s1 = (s1 + b) % 65521, s2 = (s2 + s1) % 65521;
  put32(&z, (s2 << 16) | s1);
  chunk(&png, "IDAT", z);
  chunk(&png, "IEND", {});
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return false;
  const bool ok = std::fwrite(png.data(), 1, png.size(), f) == png.size();
  return std::fclose(f) == 0 && ok;
}

}  // namespace giv::bench
