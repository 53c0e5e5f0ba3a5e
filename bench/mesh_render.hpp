// Offscreen pictures of meshes for bench/RESULTS.md: a small software rasterizer (orthographic
// camera, z-buffer, flat Lambert shading per triangle) and a PNG writer (fixed-Huffman deflate of
// pixel runs, no library). Triangles seen from behind are drawn red, so a decoded surface whose
// triangles face the wrong way shows it at a glance.
#ifndef GIV_BENCH_MESH_RENDER_HPP
#define GIV_BENCH_MESH_RENDER_HPP

#include <cstdint>
#include <string>
#include <vector>

#include "mesh_metrics.hpp"

namespace giv::bench {

struct View {
  double azimuth_deg = 30, elevation_deg = 15;  // camera direction around the mesh's centre
  int width = 320, height = 400;                // pixels of one panel
};

// Camera fitted once (to the first mesh) so that several panels share one scale and position.
struct Camera {
  double rot[3][3] = {};  // world -> view
  double center[3] = {};
  double scale = 1;  // pixels per unit
  int width = 0, height = 0;
};
Camera fit_camera(const metrics::Mesh& m, const View& v);

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;                   // row-major, 3 bytes per pixel
  int64_t front_pixels = 0, back_pixels = 0;  // pixels showing front / back faces
};
Image render(const metrics::Mesh& m, const Camera& c);
// Panels side by side, separated by a 4-pixel white gap; all must have the same height.
Image side_by_side(const std::vector<Image>& panels);

// Writes an 8-bit RGB PNG (one fixed-Huffman deflate block of literals and pixel repeats). Returns
// false on an I/O error.
bool write_png(const std::string& path, const Image& img);

}  // namespace giv::bench

#endif  // GIV_BENCH_MESH_RENDER_HPP
