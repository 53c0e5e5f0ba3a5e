// Embedding the encoder the way a capture pipeline does: each frame is reconstructed with its own
// vertex count and connectivity, handed to giv::Encoder as soon as it exists, and forgotten; the
// file goes out through a byte sink (here stdio; a socket or a memory buffer work alike). The
// "capture" is a breathing, bulging ball whose sphere is triangulated afresh at a different
// resolution every frame, like a multi-view reconstruction.
//
// Usage: giv_capture_encoder OUT.giv [--frames N] [--qp Q]
// Includes only <giv/encoder.hpp> (and Eigen through it); links giv::enc.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "giv/encoder.hpp"

namespace {

// A latitude-longitude sphere with `rings` x `segments` quads and two pole vertices, radius varied
// by a moving bulge: closed, genus 0, faces counter-clockwise seen from outside.
giv::enc::TriMesh capture_frame(int frame, int rings, int segments) {
  giv::enc::TriMesh m;
  const double pi = std::acos(-1.0), t = 0.15 * frame;
  auto point = [&](double theta, double phi) {
    const Eigen::Vector3d d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                            std::cos(theta));
    const Eigen::Vector3d bulge_dir(std::cos(t), std::sin(t), 0.3);
    const double bulge = std::exp(-4.0 * (d - bulge_dir.normalized()).squaredNorm());
    return Eigen::Vector3d((1.0 + 0.05 * std::sin(t) + 0.5 * bulge) * d);
  };
  m.V.push_back(point(0, 0));
  for (int r = 1; r < rings; ++r)
    for (int s = 0; s < segments; ++s) m.V.push_back(point(pi * r / rings, 2 * pi * s / segments));
  m.V.push_back(point(pi, 0));
  const int south = int(m.V.size()) - 1;
  auto ring = [&](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) {
    m.F.push_back({0, ring(1, s), ring(1, s + 1)});
    m.F.push_back({south, ring(rings - 1, s + 1), ring(rings - 1, s)});
    for (int r = 1; r < rings - 1; ++r) {
      m.F.push_back({ring(r, s), ring(r + 1, s), ring(r + 1, s + 1)});
      m.F.push_back({ring(r, s), ring(r + 1, s + 1), ring(r, s + 1)});
    }
  }
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUT.giv [--frames N] [--qp Q]\n", argv[0]);
    return 2;
  }
  int frames = 60, qp = 24;
  for (int i = 2; i < argc; i += 2) {
    const bool has_value = i + 1 < argc;
    if (has_value && !std::strcmp(argv[i], "--frames")) {
      frames = std::atoi(argv[i + 1]);
    } else if (has_value && !std::strcmp(argv[i], "--qp")) {
      qp = std::atoi(argv[i + 1]);
    } else {
      std::fprintf(stderr, "%s: unknown option or missing value: '%s'\n", argv[0], argv[i]);
      return 2;
    }
  }
  FILE* out = std::fopen(argv[1], "wb");
  if (!out) {
    std::fprintf(stderr, "%s: cannot open for writing\n", argv[1]);
    return 1;
  }

  giv::EncoderOptions opt;  // defaults: tiers 256, 128, 64, 10-bit, segments of 30 frames
  opt.tiers = {128, 64};
  opt.qp = qp;
  opt.frame_count_hint = uint32_t(frames);  // known up front: no patch of the header needed
  opt.progress = [](const giv::FrameStats& s) {
    std::printf("frame %3d: %5d vertices, %d extremities, stretch %.2f%s\n", s.frame, s.vertices,
                s.extremities, s.stretch, s.new_layout ? ", new layout" : "");
  };
  auto sink = [out](const uint8_t* data, size_t size) {
    return std::fwrite(data, 1, size, out) == size;
  };
  auto created = giv::Encoder::create(opt, sink);
  if (!created.is_ok()) {
    std::fprintf(stderr, "encoder: %s\n", created.status().message().c_str());
    return 1;
  }
  giv::Encoder& encoder = *created.value();
  for (int f = 0; f < frames; ++f) {
    // A new triangulation every frame: 24..39 rings, 48..77 segments.
    const giv::enc::TriMesh mesh = capture_frame(f, 24 + (f * 7) % 16, 48 + (f * 11) % 30);
    const giv::Status s = encoder.add_frame(mesh, "capture frame " + std::to_string(f));
    if (!s.is_ok()) {
      std::fprintf(stderr, "%s\n", s.message().c_str());
      return 1;
    }
  }
  const giv::Status s = encoder.finish();
  if (std::fclose(out) != 0 || !s.is_ok()) {
    std::fprintf(stderr, "%s: %s\n", argv[1], s.is_ok() ? "write error" : s.message().c_str());
    return 1;
  }
  const giv::EncoderSummary& sum = encoder.summary();
  std::printf("%s: %d frames, %d segments, %d layouts, %llu bytes\n", argv[1], sum.frames,
              sum.segments, sum.layouts, static_cast<unsigned long long>(sum.total_bytes));
  return 0;
}
