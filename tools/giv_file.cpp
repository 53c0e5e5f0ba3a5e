#include "giv_file.hpp"

#include <memory>

namespace giv::cli {

GivFile scan_giv(const std::string& path) {
  GivFile g;
  GivInput in(path);
  std::vector<uint8_t> head;
  giv_sequence_info probe{};
  try {
    probe = probe_input(&in, &head);
  } catch (const Failure& f) {
    if (f.exit_code == kExitIo) throw;
    g.problems.push_back(f.message);
    g.status = GIV_ERR_CORRUPT;
    g.bytes = in.size();
    return g;
  }
  // One decoder per tier; a pipe is not probed: its first decoder finds the tier count, and the
  // others are added by a second pass only for files (a pipe reports tier 0's bytes only).
  const uint32_t tiers = probe.tier_count ? probe.tier_count : 1;
  std::vector<std::unique_ptr<TierDecoder>> decs;
  std::vector<TierDecoder*> ptrs;
  uint64_t from = 0;
  for (uint32_t t = 0; t < tiers; ++t) {
    decs.push_back(std::make_unique<TierDecoder>("tier " + std::to_string(t), t, false, false));
    ptrs.push_back(decs.back().get());
  }
  g.tier_bytes.assign(tiers, 0);
  std::vector<uint8_t> indx;
  uint64_t index_at = 0;
  const bool has_index = in.read_index(&indx, &index_at);
  for (uint32_t t = 0; t < tiers; ++t) {
    TierDecoder* d = ptrs[t];
    d->on_unit = [&g, t](const giv_access_unit& au, giv_decoder* dec) {
      g.tier_bytes[t] += au.size;
      if (t != 0) return;
      g.frames_seen = std::max(g.frames_seen, au.frame + 1);
      if (au.is_idr) g.keyframes.push_back(au.frame);
      if (!g.segments.empty() && g.segments.back().index == au.segment) return;
      giv_frame_info fi;
      if (giv_decoder_get_frame_info(dec, au.frame, &fi) != GIV_OK) return;
      g.segments.push_back(
          {fi.segment, fi.first_frame, fi.frame_count, fi.layout_id, fi.segment_offset});
      if (g.layouts.count(fi.layout_id)) return;
      GivLayoutSummary& l = g.layouts[fi.layout_id];
      l.id = fi.layout_id;
      l.genus = fi.genus;
      l.nodes = fi.node_count;
      l.paths = fi.path_count;
      l.segments.assign(fi.boundary_segments, fi.boundary_segments + fi.tier_count);
      l.open.assign(fi.open_segments, fi.open_segments + fi.tier_count);
    };
    if (in.regular()) {
      // The index first, so that libdec checks every entry against the chunk it names.
      if (d->start(head.data(), head.size()) && has_index) d->load_index(indx);
      if (!d->warnings().empty() && t == 0) g.problems.push_back(d->warnings()[0]);
      from = d->seek(0);
    }
  }
  feed_all(&in, ptrs, from);
  g.bytes = in.regular() ? in.size() : in.offset();
  for (TierDecoder* d : ptrs) {
    if (d->failed() && g.problems.empty()) g.status = d->status();
    if (d->failed()) g.problems.push_back(d->error());
  }
  g.info = probe.tier_count ? probe : ptrs[0]->info();
  g.have_sequence = g.info.tier_count > 0;
  if (g.have_sequence) {
    giv_sequence_info now;
    if (giv_decoder_get_info(ptrs[0]->dec(), &now) == GIV_OK) {
      g.has_index = now.index_loaded != 0;
      if (g.info.frame_count == GIV_UNKNOWN_COUNT) g.info.frame_count = now.frame_count;
    }
    g.tier_bytes.resize(g.info.tier_count, 0);
  }
  if (g.has_index && has_index) g.index_offset = index_at;
  return g;
}

}  // namespace giv::cli
