// GIV encoder: public API. Frames (closed triangle meshes whose connectivity may change every
// frame) go in one at a time; a GIV file comes out through a byte sink. Per frame: validation ->
// invariant cut graph -> cut open and map to the square -> an N x N geometry image per tier. Frames
// are grouped into segments (at most `gop` frames sharing one boundary layout); each segment is
// quantized with one origin/extent and coded as one closed H.264 4:4:4 GOP per tier.
//
// Deterministic: the same frames and options give a byte-identical file, whatever `threads` is.
#ifndef GIV_ENCODER_HPP
#define GIV_ENCODER_HPP

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

// Self-contained with libenc/include and Eigen's headers on the include path (checked by the
// giv_enc_header_check target): nothing here reaches the encoder's or the decoder's sources.
#include "mesh.hpp"
#include "status.hpp"

namespace giv {

// Per-frame report (progress callback, in frame order).
struct FrameStats {
  int frame = 0;
  int vertices = 0, faces = 0;  // of the validated input mesh
  int extremities = 0;          // cut-graph nodes of kind "extremity"
  double cut_length = 0;        // total 3D length of the cut paths
  double stretch = 0;           // parameterization stretch reported by the chart (tier 0)
  int flipped = 0;              // flipped parameter triangles of the chart (0 on a valid map)
  int unfilled = 0;             // grid samples the resampler filled from a neighbour, all tiers
  double resample_error = 0;    // of the chart before sample tracking (ChartStats), of the diagonal
  bool new_layout = false;      // this frame starts a new boundary layout (and an IDR)
  bool map_held = false;        // resampled through an earlier frame's map (hold_map)
  int samples_tracked = 0;  // interior samples moved by sample tracking (track_radius), all tiers
  // Why (when new_layout): "first", "structure:<cut graph reason>", "walk" (same cut structure,
  // another boundary walk), "stretch" (kept allocation too stretched), "chart" (it did not fit),
  // "gop" (allocation renewed where the GOP restarts the segment), "fold" / "squeeze" (the kept
  // cut folded the map / stretched it far beyond the recent frames': this frame was cut afresh,
  // and the next frames follow the fresh cut), "baseline" (--no-temporal: every frame is cut
  // afresh), "other" (none of these: a bug to report).
  std::string layout_change;
  double seconds_features = 0, seconds_cut_graph = 0, seconds_chart = 0, seconds_total = 0;
  // MSE between this frame's tier-0 geometry image and the previous frame's, per coordinate, in
  // 8-bit pixel units (the step is the larger frame's bounding-box side / 255); -1 for frame 0.
  double temporal_mse_8bit = -1;
  std::string source_name;
  std::string warnings;  // validation warnings (repairs, dropped components), "" if none
  // Input conditioning (EncoderOptions::condition) on this frame.
  struct Conditioning {
    int welded_vertices = 0;    // coincident boundary vertices merged
    int degenerate_faces = 0;   // faces with a repeated vertex (after welding) removed
    int duplicate_faces = 0;    // faces repeating an earlier face's vertex set removed
    int nonmanifold_edges = 0;  // edges with more than two faces, split
    int split_vertices = 0;     // vertex copies made so that each vertex has one fan of faces
    int flipped_faces = 0;      // faces reoriented to agree with their neighbours
    int orientation_cuts = 0;   // edges cut open in a non-orientable component
  } conditioning;
};

struct EncoderOptions {
  std::vector<int> tiers = {256, 128, 64};  // grid size N per tier, tier 0 first (3..4096)
  int bit_depth = 10;                       // 10 (yuv444p10le) or 8 (yuv444p; previews)
  enum class Rate { kQp, kCrf, kBitrate };
  Rate rate = Rate::kQp;
  int qp = 20;  // kQp, 0..51
  // kCrf: x264's rate factor, which x264 states in its 8-bit scale while qp is the bit depth's own
  // quantizer: at 10 bits crf N aims at about the quality of qp N + 12 (crf 0 is not lossless at 10
  // bits: use `lossless`).
  double crf = 20;
  // kBitrate: average bitrate of each tier in kbit/s, with a VBV of that rate whose buffer holds a
  // segment's worth (at most one second), as streaming ladders are specified. Samba, 256,128,64 at
  // 600,200,60 kbit/s: 2,394 / 839 / 290 B per frame against 2,500 / 833 / 250.
  int bitrate_kbps = 0;
  // One value per tier (tier order) instead of the single qp / crf / bitrate_kbps above, for the
  // chosen rate mode: e.g. an adaptive-streaming ladder of {1500, 500, 150} kbps for tiers
  // {256, 128, 64}, or a coarser quantizer on the small tiers. Empty = the single value for every
  // tier; otherwise exactly one entry per tier, each in the single value's range.
  std::vector<int> tier_qp;
  std::vector<double> tier_crf;
  std::vector<int> tier_bitrate_kbps;
  bool lossless = false;  // qp 0: the geometry images are coded bit-exactly
  int gop = 30;           // frames per segment (IDR in every tier at every segment start and
                          // every layout change)
  bool temporal = true;   // false = baseline: fresh cut and layout every frame (GIS baseline)
  // Stretch-reducing reweighting of the mean value map (Yoshizawa et al.), 0..64 solves. Without it
  // limbs cut along their length are squeezed exponentially towards the cut tips (Samba, N = 128,
  // lossless: Hausdorff 6.1% of the diagonal with 0, 0.6-0.9% with 8). The last iterate is used:
  // on Samba the stretch is lowest after 3-4 reweightings and grows after; 3 gave the lowest
  // Hausdorff (first 30 frames, unquantized: 0.80% vs 0.99% with 2 and 0.83% with 8).
  int stretch_iterations = 3;
  bool largest_component = false;  // keep only the largest component of each frame
  // Input conditioning before validation: weld coincident boundary vertices (atlas seams), drop
  // degenerate and duplicate faces, split non-manifold edges and vertices, orient consistently.
  // The surface does not move; a clean manifold input is passed through unchanged. Counted in
  // FrameStats::conditioning. false: such defects are errors (or validation's own repairs).
  bool condition = true;
  // Boundary vertices closer than this fraction of the bounding-box diagonal are welded too
  // (0 = exactly coincident ones only). 0..0.01.
  double weld_tolerance = 0;
  uint32_t fps_num = 30, fps_den = 1;
  int threads = 2;  // 1: everything on the caller's thread; >= 2: the caller's thread builds
                    // cut graphs while `threads` chart threads chart up to 4 frames ahead and
                    // commit them in order (coding, writing). x264 always runs single-threaded.
                    // After a fresh cut is kept (fresh_cut_*), frames cut ahead are cut again
                    // and the pipeline drains once (pcow at 128, qp 32: 7.5 -> 9.4 s wall).
  // x264 preset. veryslow: -9% bytes at equal Hausdorff distance against medium on Samba (128 tier,
  // qp 30-38), for ~6 ms more x264 CPU per frame (charting costs ~0.65 s per frame).
  std::string preset = "veryslow";
  // Constant-qp mode only: per-macroblock quantizer offsets, -strength * log2 of a macroblock's
  // largest 3D step between samples relative to the median, clamped to +-10, so the limb tips
  // (where the Hausdorff maxima are) get a finer quantizer. 0 = one quantizer per frame type.
  // 0..20. Samba, 128 tier, qp 28-38: BD-rate -21% (bytes at equal mean Hausdorff distance) with
  // 5 against 0; 3 gave -17%, 7 -15%. Plain H.264 either way: the decoder is not affected.
  double mb_qp_offset_strength = 5;
  // A frame whose chart has at least this many flipped triangles is cut afresh (no temporal
  // prior) and charted again; the fresh cut is kept if it folds less (a new layout). A kept cut
  // can run a path where the map folds: samba-fixed1000 frames 145-148 had 8-29 flipped
  // triangles and a lossless Hausdorff distance of 5.9% of the diagonal (qp 32: mean 0.0162 ->
  // 0.0152, max 0.058 -> 0.036, +2.1% bytes). Single flips come from the stretch reweighting and
  // cost nothing visible, while a fresh cut costs a new layout (Samba with 1, when a fresh cut
  // was two layouts, there and back: +9.9% bytes for Hausdorff 0.01437 -> 0.01418; with 3: +5.3%
  // for 0.01409). The frames after a fresh cut that is kept follow it. 0 = never.
  int fresh_cut_flips = 3;
  // Likewise for a chart whose stretch exceeds this many times the median of the last 8 frames'
  // (a squeezed strip between two paths); 0 = never. Each fresh cut is a layout jump in the
  // temporal MSE. Samba-mixed, 128 tier, qp 32 (bytes / Hausdorff mean, max / temporal MSE):
  // 0: 317,878 / 0.0176, 0.053 / 211; 3: 323,982 / 0.0164, 0.043 / 290; 2: 311,288 / 0.0160,
  // 0.040 / 251; 1.5: 317,586 / 0.0152, 0.024 / 510 (samba-fixed1000: 0: 207,670 / 0.0157 /
  // 55.8; 2: 201,507 / 0.0152 / 61.5; 1.5: 202,746 / 0.0153 / 59.6; Samba has no such frame).
  double fresh_cut_stretch = 2.0;
  // Frames with fewer vertices are first refined to this many by splitting their longest edges
  // at the midpoint: the same surface, but room for the cut paths (on a coarse mesh they zigzag
  // along its few edges, and their route flips between frames) and for the map inside each input
  // triangle. 0 = never. 128 tier, qp 32 (bytes / mean Hausdorff / temporal MSE / layouts):
  // samba-mixed 0: 311,288 / 0.0166 / 252 / 36; 4000: 178,627 / 0.0157 / 31 / 8; 8000: 158,088 /
  // 0.0151 / 27 / 7. samba-fixed1000 0: 201,507 / 0.0152 / 62 / 11; 8000: 127,533 / 0.0156 / 19 /
  // 6. Static genus 3 elephant (2,775 vertices), lossless: Hausdorff 0.082 -> 0.007. Samba (10k
  // vertices) is not refined; a 1,000-vertex frame is charted about 3x slower. A refined frame
  // whose map folds (fresh_cut_flips) is cut and charted as given if that folds less (tvmc-dancer,
  // largest piece: 97.5 KB / Hausdorff 0.087 refined, 77.3 / 0.041 as given, 73.6 / 0.034 so).
  int refine_vertices = 8000;
  // A frame with the same faces as the one before (a tracked mesh: Samba, pcow, horse-gallop) is
  // resampled through the last charted frame's map while its cut structure and allocation stay:
  // every sample stays on the same point of the surface, so consecutive geometry images differ
  // only by the motion, and the frame is not cut open nor solved. The frame is charted afresh
  // when the held map stretches more than 1.25 times on it, and at each segment start, where the
  // held map is kept if the fresh chart misses more of the surface (resample_error). Temporal
  // mode only.
  // 128 tier, qp 32 (bytes / mean Hausdorff), off -> on: Samba 97,974 / 0.0142 -> 66,713 /
  // 0.0134; horse-gallop 65,491 / 0.0149 -> 34,479 / 0.0172; pcow 277,853 / 0.0168 -> 179,277 /
  // 0.0180. BD-rate at equal mean Hausdorff distance (qp 28-36): Samba -35%, horse-gallop -32%,
  // pcow -28%.
  bool hold_map = true;
  // A frame charted afresh inside a segment (its own connectivity, or a tracked mesh whose held
  // map was given up) has its parameter domain warped by a smooth flow of at most this many grid
  // units of a 128 grid (scaled to each tier's size: 8 at 256, 2 at 64), so that its samples come
  // near the previous frame's (sample_tracking.hpp): each frame's map is solved on its own
  // connectivity, so without this every sample slides a little over the surface from frame to
  // frame. The cut (the square's border) is not moved; samples stay on the frame's surface.
  // 0 = off; at most 16. Temporal mode only. qp 30 (bytes / mean Hausdorff), off -> 4: 128 tier:
  // samba-fixed1000 158,539 / 0.0147 -> 140,149 / 0.0143; samba-mixed 196,798 / 0.0140 -> 178,448
  // / 0.0143; tvmc-pent 56,940 / 0.0116 -> 55,649 / 0.0122 (flat faces and sharp edges: the one
  // sequence where it costs quality). samba-fixed1000 at 256: 374,601 / 0.0100 -> 339,398 / 0.0102
  // (radius 4 unscaled: 350,438 / 0.0103); at 64: 69,289 / 0.0201 -> 62,883 / 0.0201.
  double track_radius = 4;
  uint32_t frame_count_hint = 0;  // > 0: frame count written in the sequence header up front
                                  // (else it is patched at finish() if a patch callback exists)
  std::function<void(const FrameStats&)> progress;  // called from the charting thread
};

struct EncoderSummary {
  int frames = 0;
  int segments = 0;
  int layouts = 0;                   // distinct boundary layouts
  std::vector<uint64_t> tier_bytes;  // H.264 bytes per tier
  uint64_t total_bytes = 0;          // whole file
  double seconds = 0;                // wall time from create() to finish()
  double seconds_features = 0, seconds_chart = 0, seconds_video = 0;  // summed per stage
  // threads >= 2: frames charted before the previous frame was committed, and how many charts
  // were made again because a frame before them changed the boundary allocation.
  int charts_ahead = 0, charts_ahead_redone = 0;
  int frames_held = 0;  // frames resampled through an earlier frame's map (hold_map)
};

class Encoder {
 public:
  // Receives the file's bytes in order; returns false on a write error (the encoder then fails
  // with kIoError). Never called concurrently; with threads >= 2 it may run on one of the
  // encoder's chart threads (as `progress` does), and finish() returns after its last call. The
  // bytes are only valid during the call.
  using Sink = std::function<bool(const uint8_t* data, size_t size)>;
  // Optional, for seekable outputs: overwrites `size` bytes at `offset` (already written through
  // the sink). Used once, by finish(), to fill in the frame count when it was not known up front.
  using Patch = std::function<bool(uint64_t offset, const uint8_t* data, size_t size)>;

  // Checks the options and starts the file (file header and sequence header go to sink).
  static StatusOr<std::unique_ptr<Encoder>> create(const EncoderOptions& options, Sink sink,
                                                   Patch patch = nullptr);
  ~Encoder();
  Encoder(const Encoder&) = delete;
  Encoder& operator=(const Encoder&) = delete;

  // Encodes the next frame. source_name names it in messages (usually the file path). Errors are
  // sticky: after a failure every later call returns it.
  Status add_frame(const enc::TriMesh& mesh, const std::string& source_name);
  // Codes the pending segment, writes the index and closes the file.
  Status finish();

  const EncoderSummary& summary() const;

 private:
  struct Impl;
  explicit Encoder(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace giv

#endif  // GIV_ENCODER_HPP
