// Built-in synthetic 3D video: an animated implicit-surface performer, polygonized independently in
// every frame so that vertex count and connectivity change per frame, as in a multi-view
// reconstruction. Frames are produced one at a time (streaming): nothing is kept between calls.
#ifndef GIV_ENC_SYNTH_HPP
#define GIV_ENC_SYNTH_HPP

#include <cstdint>

#include "mesh.hpp"

namespace giv::enc {

struct SynthOptions {
  int frames = 60;      // length of the video; the motion loops over it seamlessly
  uint64_t seed = 1;    // drives the per-frame grid jitter and the motion phases
  int genus = 0;        // 0: plain performer; 1: a ring held in the right hand; 2: one per hand
  int resolution = 56;  // grid cells along the performer's height (48..1024)
  double fps = 30.0;    // only used to time the motion
};

// Checks the options; returns nullptr when valid, else a static text saying what is wrong.
const char* synth_options_error(const SynthOptions& options);

// Frame `frame` (0-based) of the video. Always a closed, 2-manifold, single-component mesh of genus
// `options.genus` with counter-clockwise outward faces, in metres, y up. Deterministic for
// (options, frame). Invalid options yield an empty mesh.
TriMesh synth_frame(const SynthOptions& options, int frame);

}  // namespace giv::enc

#endif  // GIV_ENC_SYNTH_HPP
