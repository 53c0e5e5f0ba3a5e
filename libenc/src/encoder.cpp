// The GIV encoder pipeline: validate -> cut graph -> chart -> segment buffering -> quantization ->
// H.264 per tier -> container. With threads >= 2 the caller's thread builds cut graphs while
// `threads` chart threads chart the waiting frames ahead with the latest committed allocation
// (used only if the sequential order would pass the same one) and commit them in frame order
// (chart stage, quantization, H.264, writing): output is deterministic.
#include "giv/encoder.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <type_traits>
#include <utility>

#include "chart.hpp"
#include "cut_graph_builder.hpp"
#include "h264_encoder.hpp"
#include "mesh_refine.hpp"
#include "mesh_condition.hpp"
#include "mesh_validate.hpp"
#include "sample_tracking.hpp"
#include "writer/container_writer.hpp"

namespace giv {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

bool same_layout(const fmt::Layout& a, const fmt::Layout& b) {
  if (a.genus != b.genus || a.node_count != b.node_count || a.paths.size() != b.paths.size() ||
      a.tiers.size() != b.tiers.size()) {
    return false;
  }
  for (size_t i = 0; i < a.paths.size(); ++i) {
    if (a.paths[i].start_node != b.paths[i].start_node ||
        a.paths[i].end_node != b.paths[i].end_node) {
      return false;
    }
  }
  for (size_t t = 0; t < a.tiers.size(); ++t) {
    const auto& x = a.tiers[t];
    const auto& y = b.tiers[t];
    if (x.grid_size != y.grid_size || x.segments.size() != y.segments.size()) return false;
    for (size_t s = 0; s < x.segments.size(); ++s) {
      const auto& p = x.segments[s];
      const auto& q = y.segments[s];
      if (p.start != q.start || p.length != q.length || p.path != q.path ||
          p.reversed != q.reversed) {
        return false;
      }
    }
  }
  return true;
}

Status with_context(const Status& s, int frame, const std::string& name, const char* stage) {
  if (s.is_ok()) return s;
  // Stages that already name themselves ("cut graph: ...") are not named twice.
  const std::string prefix = std::string(stage) + ": ";
  const bool named = s.message().compare(0, prefix.size(), prefix) == 0;
  return Status(s.code(), "frame " + std::to_string(frame) + " (" + name +
                              "): " + (named ? "" : prefix) + s.message());
}

// A chart on a kept allocation whose stretch exceeds the previous frame's by this factor is redone
// with a fresh allocation. Samba (128 tier): consecutive frames on a kept allocation differ by at
// most 1.19x (frames 88-89); the allocation of frame 45 no longer suits frame 62 (2.44 -> 3.71,
// 1.52x; a fresh one gives 1.82, and a lower Hausdorff distance on the frames after). The fresh
// chart replaces the kept one only if its stretch is lower by kFreshGain: a new layout costs an
// IDR and a jump of the geometry image, not worth it for 4.86 -> 4.47 (pcow frame 69). 2 still
// takes Samba's 3.71 -> 1.82; against 1.25, 128 tier qp 32: samba-mixed 37 layouts instead of 40,
// pcow 79 instead of 85, samba-fixed1000 13 instead of 14, Hausdorff mean within +-0.00025.
constexpr double kStretchJump = 1.4;
constexpr double kFreshGain = 2.0;
// A fresh cut (fresh_cut_flips / fresh_cut_stretch) replaces a squeezed chart if this much less
// stretched: the kept cut's frame is badly sampled, not merely drifting.
constexpr double kRecutGain = 1.25;
// A held map is given up (the frame is charted afresh, keeping the allocation) once its stretch
// on the frame exceeds this many times its stretch on the frame it was made for. Samba, 128 tier,
// qp 29 (bytes / Hausdorff): 1.1: 85,147 / 0.01245; 1.25: 86,716 / 0.01200; 1.5 (never given
// up): 84,460 / 0.01218.
constexpr double kHoldStretchGrowth = 1.25;

// B-frames per run in every tier's H.264 (access units are written in decode order with their
// presentation frame; spec/video.md).
constexpr int kBFrames = 3;

// Mean squared difference of two same-size images per coordinate, in units of 1/255 of the larger
// bounding-box side of the two.
double temporal_mse_8bit(const enc::GeometryImage& a, const enc::GeometryImage& b) {
  if (a.xyz.size() != b.xyz.size() || a.xyz.empty()) return -1;
  float lo[3], hi[3];
  for (int c = 0; c < 3; ++c) {
    lo[c] = std::numeric_limits<float>::max();
    hi[c] = std::numeric_limits<float>::lowest();
  }
  for (const auto* im : {&a, &b}) {
    for (size_t i = 0; i < im->xyz.size(); ++i) {
      const int c = int(i % 3);
      lo[c] = std::min(lo[c], im->xyz[i]);
      hi[c] = std::max(hi[c], im->xyz[i]);
    }
  }
  const double side =
      std::max({double(hi[0]) - lo[0], double(hi[1]) - lo[1], double(hi[2]) - lo[2]});
  if (!(side > 0)) return 0;
  const double step = side / 255.0;
  double s = 0;
  for (size_t i = 0; i < a.xyz.size(); ++i) {
    const double d = (double(a.xyz[i]) - b.xyz[i]) / step;
    s += d * d;
  }
  return s / double(a.xyz.size());
}

// One frame handed from the cut-graph stage to the chart stage.
struct Job {
  int frame = 0;
  std::string name;
  enc::TriMesh mesh;
  enc::TriMesh
      unrefined;  // the frame as given when `mesh` is refined (refine_vertices), else empty
  std::vector<std::array<int, 2>> midpoint_of;  // refinement: the vertices each added one halves
  bool refined() const { return !unrefined.V.empty(); }
  const enc::TriMesh& input() const { return refined() ? unrefined : mesh; }
  bool hold_candidate = false;  // same faces as the frame before (EncoderOptions::hold_map)
  enc::CutGraph cut;
  int cut_gen = 0;  // generation of the builder that cut it (Impl::cut_gen)
  FrameStats stats;
};

void set_cut_stats(const enc::TriMesh& mesh, const enc::CutGraph& cut, FrameStats* st) {
  st->extremities = 0;
  st->cut_length = 0;
  for (const auto& n : cut.nodes) st->extremities += n.kind == 1;
  for (const auto& p : cut.paths)
    for (size_t i = 1; i < p.vertices.size(); ++i)
      st->cut_length += (mesh.V[size_t(p.vertices[i])] - mesh.V[size_t(p.vertices[i - 1])]).norm();
}

// Cuts `mesh` with `b`. When the temporal prior cannot follow the frame, cuts it from scratch (a
// new layout follows).
Status cut_frame(enc::CutGraphBuilder* b, bool temporal, const enc::TriMesh& mesh,
                 enc::CutGraph* cut, enc::CutGraphStats* cgs) {
  Status s = b->build(mesh, cut, cgs);
  if (!s.is_ok() && temporal) {
    b->reset();
    *cgs = enc::CutGraphStats();
    s = b->build(mesh, cut, cgs);
  }
  return s;
}

bool same_allocation(const enc::BoundaryAllocation& a, const enc::BoundaryAllocation& b) {
  return a.structure_key == b.structure_key && a.walk == b.walk && a.intervals == b.intervals;
}

// The first chart_frame call of a frame: a pure function of the frame and of the allocation
// passed in, so it can be computed ahead (on another thread) and used if the allocation the
// sequential order would pass turns out to be the same.
struct FirstChart {
  bool deferred = false;  // not charted: a hold candidate, decided at its commit (chart_stage)
  bool reuse = false;
  enc::BoundaryAllocation used;  // the allocation passed in (when reuse)
  Status status;
  enc::ChartResult chart;
  double seconds = 0;
};

}  // namespace

struct Encoder::Impl {
  EncoderOptions opt;
  writer::ContainerWriter writer;
  Clock::time_point t_start = Clock::now();
  EncoderSummary summary;

  // Cut-graph stage (caller's thread).
  std::unique_ptr<enc::CutGraphBuilder> builder;
  int builder_gen = 0;  // the generation `builder` continues (cut_gen when up to date)
  // Fresh cuts for frames whose kept cut folds or squeezes the map (chart stage, one committer
  // at a time). A fresh cut that is kept is followed from then on: its builder becomes
  // track_builder and cut_gen is bumped; frames already cut by `builder` (an older generation)
  // are cut again by track_builder at their commit, and the cut stage takes track_builder over
  // once those are committed. Following the fresh cut costs one layout jump, not two (there and
  // back to a cut that squeezes the map).
  std::unique_ptr<enc::CutGraphBuilder> fresh_builder;
  std::unique_ptr<enc::CutGraphBuilder> track_builder;
  int cut_gen = 0;  // written by the committer under mu
  int next_frame = 0;
  std::vector<std::array<int, 3>> prev_input_faces;  // the last frame's, for hold_candidate
  size_t prev_input_vertices = 0;

  // Chart stage: the committing chart thread, or the caller's thread when threads == 1.
  enc::ChartOptions chart_options;
  enc::BoundaryAllocation allocation;
  bool have_allocation = false;
  std::optional<enc::GeometryImage> prev_tier0;
  // The map later frames with the same faces are resampled through (hold_map): the last chart
  // that was not itself held, with how its input was refined. Its input has the faces of the frame
  // committed last (every frame that is not held makes the new one), so a hold candidate (same
  // faces as the frame before) has them too.
  struct Held {
    std::shared_ptr<const enc::FrameMap> map;
    std::vector<std::array<int, 2>> midpoint_of;
  };
  std::optional<Held> held;
  std::deque<double> recent_stretch;  // tier-0 stretch of the last kRecentFrames charts
  static constexpr size_t kRecentFrames = 8;
  double usual_stretch() const {  // median of recent_stretch, 0 if none
    if (recent_stretch.empty()) return 0;
    std::vector<double> v(recent_stretch.begin(), recent_stretch.end());
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  }
  // The open segment.
  fmt::Layout seg_layout;
  std::vector<std::vector<enc::GeometryImage>> seg_images;  // [frame][tier]
  int seg_first_frame = 0;
  fmt::Layout last_layout;
  bool have_last_layout = false;
  uint32_t next_layout_id = 0;

  // Chart threads (threads >= 2). The caller's thread appends jobs to `window` (frames
  // [committed, committed + window.size())). Each chart thread takes the first job not yet
  // charted and computes its first chart with the allocation its predecessor is predicted to
  // leave (the last commit's, the predecessor's own chart's, or the one it keeps), then commits
  // every leading job that is ready, in frame order, one committer at a time. A commit checks the
  // speculation against the sequential state (redoing it if it differs) and runs chart_stage: every
  // stage stays sequential in effect and output is deterministic. A job whose predecessor's
  // allocation cannot be predicted yet (it is being charted afresh) waits: wasted charts cost CPU.
  struct Slot {
    Job job;
    bool started = false, done = false;
    int spec_commit = 0;  // frames committed when its first chart started
    bool spec_have = false;
    enc::BoundaryAllocation spec_alloc;  // the allocation state it was charted with
    FirstChart first;
    // Being committed (`first` is moved out): the allocation it leaves, if known beforehand.
    bool in_commit = false, out_known = false;
    enc::BoundaryAllocation out_alloc;
  };
  // An allocation state (have, *alloc), or unknown.
  struct Pred {
    bool known = false, have = false;
    const enc::BoundaryAllocation* alloc = nullptr;
  };
  static constexpr size_t kWindow = 4;  // frames in flight: memory stays bounded
  std::vector<std::thread> workers;
  std::mutex mu;
  std::condition_variable cv;
  std::deque<std::unique_ptr<Slot>> window;
  int committed = 0;
  bool committing = false;
  bool closing = false;
  // The allocation state after the last commit, as speculation sees it (guarded by mu).
  enc::BoundaryAllocation pub_allocation;
  bool pub_have = false;
  Status error;  // first failure (sticky)
  bool finished = false;

  // The public header spells the sink types out so that it needs none of the writer's headers.
  static_assert(std::is_same_v<Encoder::Sink, writer::ContainerWriter::Sink> &&
                std::is_same_v<Encoder::Patch, writer::ContainerWriter::Patch>);

  Impl(const EncoderOptions& o, Encoder::Sink sink, Encoder::Patch patch)
      : opt(o), writer(std::move(sink), std::move(patch)) {}

  ~Impl() { stop_workers(); }

  Status sticky() {
    std::lock_guard<std::mutex> l(mu);
    return error;
  }
  void set_error(const Status& s) {
    std::lock_guard<std::mutex> l(mu);
    if (error.is_ok()) error = s;
    cv.notify_all();
  }

  void start_workers(int n) {
    for (int i = 0; i < n; ++i) workers.emplace_back([this] { chart_loop(); });
  }

  void stop_workers() {
    if (workers.empty()) return;
    {
      std::lock_guard<std::mutex> l(mu);
      closing = true;
    }
    cv.notify_all();
    for (auto& w : workers) w.join();
    workers.clear();
  }

  // Whether a first chart computed for `job` is the one the sequential order would make after the
  // allocation state (have_now, alloc_now): speculation's test.
  bool still_valid(const Job& job, const FirstChart& f, bool have_now,
                   const enc::BoundaryAllocation& alloc_now) const {
    const bool reuse = reuse_decision(job, have_now, alloc_now);
    return reuse == f.reuse && (!reuse || same_allocation(alloc_now, f.used));
  }

  // Whether a first chart is the one the sequential order makes at this commit: decided by
  // reuse_decision(job), the committer's own rule, whatever speculation assumed.
  bool commit_valid(const Job& job, const FirstChart& f) const {
    const bool reuse = reuse_decision(job);
    return reuse == f.reuse && (!reuse || same_allocation(allocation, f.used));
  }

  // The allocation state a slot is predicted to leave, given the one before it (mu held). Unknown
  // when it is charted afresh and not done, or when its chart failed (chart_stage retries).
  Pred predict_after(const Slot& s, const Pred& before) const {
    if (!opt.temporal) return before;  // no allocation is ever kept
    Pred p;
    if (s.in_commit) {
      if (s.out_known) p.known = true, p.have = true, p.alloc = &s.out_alloc;
    } else if (s.done) {
      if (s.first.deferred) return before;  // held, the allocation stays; else revalidated
      if (s.first.status.is_ok())
        p.known = true, p.have = true, p.alloc = &s.first.chart.allocation;
    } else if (s.started && reuse_decision(s.job, s.spec_have, s.spec_alloc)) {
      p.known = true, p.have = true, p.alloc = &s.spec_alloc;  // kept when it fits
    }
    return p;
  }

  // Charts done with an allocation state that is now known not to be the sequential one are
  // marked for charting again, on any free thread (mu held).
  void revalidate() {
    Pred before{true, pub_have, &pub_allocation};
    for (auto& w : window) {
      if (w->done && !w->in_commit && !w->first.deferred && before.known &&
          !still_valid(w->job, w->first, before.have, *before.alloc)) {
        w->started = w->done = false;
        ++summary.charts_ahead_redone;
      }
      before = predict_after(*w, before);
    }
  }

  // The first slot not started and the state to chart it with, if it can be predicted (mu held).
  Slot* next_todo(Pred* with) {
    Pred before{true, pub_have, &pub_allocation};
    for (auto& w : window) {
      if (!w->started) {
        *with = before;
        return before.known || w->job.hold_candidate ? w.get() : nullptr;
      }
      before = predict_after(*w, before);
    }
    return nullptr;
  }

  void chart_loop() {
    std::unique_lock<std::mutex> l(mu);
    for (;;) {
      if (!error.is_ok() || (closing && window.empty())) return;
      Pred with;
      Slot* todo = next_todo(&with);
      if (todo) {
        todo->started = true;
        todo->spec_commit = committed;
        todo->spec_have = with.have;
        todo->spec_alloc = with.alloc ? *with.alloc : enc::BoundaryAllocation();
        l.unlock();
        FirstChart f =
            todo->job.hold_candidate
                ? deferred_chart()
                : first_chart(todo->job,
                              reuse_decision(todo->job, todo->spec_have, todo->spec_alloc),
                              todo->spec_alloc);
        l.lock();
        todo->first = std::move(f);
        todo->done = true;
        revalidate();
        cv.notify_all();  // its successor may be predictable now
      }
      const bool commit = !committing && !window.empty() && window.front()->done;
      if (commit) {
        committing = true;
        Slot* sl = window.front().get();
        sl->in_commit = true;
        const bool valid = sl->first.deferred || commit_valid(sl->job, sl->first);
        sl->out_known = valid && !sl->first.deferred && sl->first.status.is_ok();
        if (sl->out_known) sl->out_alloc = sl->first.chart.allocation;
        l.unlock();
        const bool ahead = sl->spec_commit < sl->job.frame;
        bool redone = false;
        if (!valid) {
          sl->first = first_chart(sl->job, reuse_decision(sl->job), allocation);
          redone = true;
        }
        const Status s = chart_stage(std::move(sl->job), std::move(sl->first));
        l.lock();
        committing = false;
        summary.charts_ahead += ahead;
        summary.charts_ahead_redone += redone;
        if (!s.is_ok() && error.is_ok()) error = s;
        window.pop_front();
        ++committed;
        pub_allocation = allocation;
        pub_have = have_allocation;
        revalidate();
        cv.notify_all();
        continue;
      }
      if (todo) continue;
      cv.wait(l);
    }
  }

  bool reuse_decision(const Job& job, bool have, const enc::BoundaryAllocation& alloc) const {
    return opt.temporal && have && alloc.structure_key == job.cut.structure_key;
  }
  bool reuse_decision(const Job& job) const {
    // Renewed when the GOP restarts the segment (an IDR anyway): kept longer, an allocation drifts
    // away from the path lengths (Samba, 80 frames on one: Hausdorff up to +1% of the diagonal).
    // Speculative charts cannot see the segment length; the commit re-checks with this rule.
    return reuse_decision(job, have_allocation, allocation) && int(seg_images.size()) < opt.gop;
  }

  static FirstChart deferred_chart() {
    FirstChart f;
    f.deferred = true;
    return f;
  }

  FirstChart first_chart(const Job& job, bool reuse, const enc::BoundaryAllocation& alloc) const {
    const Clock::time_point t0 = Clock::now();
    FirstChart f;
    f.reuse = reuse;
    if (reuse) f.used = alloc;
    f.status =
        enc::chart_frame(job.mesh, job.cut, chart_options, reuse ? &f.used : nullptr, &f.chart);
    f.seconds = since(t0);
    return f;
  }

  Status submit(Job job) {
    if (workers.empty()) {
      FirstChart first =
          job.hold_candidate ? deferred_chart() : first_chart(job, reuse_decision(job), allocation);
      return chart_stage(std::move(job), std::move(first));
    }
    std::unique_lock<std::mutex> l(mu);
    cv.wait(l, [this] { return window.size() < kWindow || !error.is_ok(); });
    if (!error.is_ok()) return error;
    auto sl = std::make_unique<Slot>();
    sl->job = std::move(job);
    window.push_back(std::move(sl));
    cv.notify_all();
    return Status::ok();
  }

  // `first` is the frame's first chart_frame call, made with the allocation this (sequential)
  // point passes: the rest of the stage is the same whoever computed it.
  Status chart_stage(Job job, FirstChart first) {
    if (job.cut_gen != cut_gen) {  // cut before a fresh cut that is followed
      GIV_RETURN_IF_ERROR(recut(&job));
      if (!first.deferred) first = first_chart(job, reuse_decision(job), allocation);
    }
    const Clock::time_point t0 = Clock::now();
    enc::ChartResult chart;
    const Hold hold = first.deferred ? hold_chart(job, &chart) : Hold::kNo;
    bool held_now = hold == Hold::kYes;
    bool reuse = true;
    double seconds = 0;
    if (!held_now) {
      enc::ChartResult held_chart = std::move(chart);
      const bool ahead = !first.deferred;  // else charted here, inside since(t0)
      if (!ahead) first = first_chart(job, reuse_decision(job), allocation);
      if (hold == Hold::kSegmentStart &&
          (!first.status.is_ok() ||
           held_chart.stats.resample_error <= first.chart.stats.resample_error)) {
        chart = std::move(held_chart);  // the held map still samples the surface as well
        held_now = true;
      } else {
        reuse = first.reuse;
        if (ahead) seconds = first.seconds;
        GIV_RETURN_IF_ERROR(chart_as_usual(&job, reuse, std::move(first), &chart));
      }
    }
    job.stats.map_held = held_now;
    summary.frames_held += held_now;
    if (!held_now) track(&job, &chart);
    if (opt.temporal && opt.hold_map && !held_now && chart.map) {
      Held h;
      h.map = chart.map;
      if (job.refined()) h.midpoint_of = job.midpoint_of;
      held = std::move(h);
    }
    return chart_done(std::move(job), reuse, seconds + since(t0), std::move(chart));
  }

  // Sample tracking of a chart that was not held, against the previous frame of the open segment
  // (none at a segment start: an IDR follows, and the fresh chart's own grid is the better start).
  void track(Job* job, enc::ChartResult* chart) const {
    if (!opt.temporal || !(opt.track_radius > 0) || !chart->map || seg_images.empty() ||
        int(seg_images.size()) >= opt.gop || !same_layout(chart->layout, seg_layout))
      return;
    const enc::FrameMap& m = *chart->map;
    // Smallest tier first: each larger tier starts from the flow of the one before (the same
    // parameter domain on a finer grid) and needs fewer sweeps (sample_tracking.cpp).
    const size_t tiers = std::min(chart->images.size(), m.uv.size());
    std::vector<size_t> order(tiers);
    for (size_t t = 0; t < tiers; ++t) order[t] = t;
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return chart->images[a].n < chart->images[b].n; });
    enc::TrackFlow flow;
    for (size_t t : order) {
      enc::TrackStats ts;
      // The slide is about proportional to the grid size: the radius is given for a 128 grid.
      const double radius = opt.track_radius * (chart->images[t].n - 1) / 127.0;
      enc::TrackFlow next;
      enc::track_samples(m.cut_mesh, m.uv[t], seg_images.back()[t], radius, &chart->images[t], &ts,
                         flow.n > 0 ? &flow : nullptr, &next);
      flow = std::move(next);
      job->stats.samples_tracked += ts.moved;
    }
  }

  // Whether a hold candidate is resampled through the held map (*chart receives the held chart).
  // kNo: the sequential state does not keep the allocation (another cut structure), or the map
  // stretched more than kHoldStretchGrowth times
  // on it (limbs that bend far from the pose the map was made on squeeze their samples).
  // kSegmentStart: the segment is full; the frame is also charted afresh and the held map kept if
  // it misses no more of the surface (resample_error): an IDR comes anyway, but a map made on an
  // unlucky pose (Samba frame 30 misses the toes of one foot) would be held for a whole segment.
  // kYes otherwise.
  enum class Hold { kNo, kYes, kSegmentStart };
  Hold hold_chart(const Job& job, enc::ChartResult* chart) const {
    if (!held || !reuse_decision(job, have_allocation, allocation) ||
        !same_allocation(allocation, held->map->allocation))
      return Hold::kNo;
    const enc::TriMesh& in = job.input();
    if (in.V.size() + held->midpoint_of.size() != held->map->mesh_vertices) return Hold::kNo;
    enc::TriMesh charted;  // refined as the held frame was, at this frame's positions
    charted.V = in.V;
    charted.V.reserve(in.V.size() + held->midpoint_of.size());
    for (const auto& [a, b] : held->midpoint_of)
      charted.V.push_back(0.5 * (charted.V[size_t(a)] + charted.V[size_t(b)]));
    if (!enc::chart_with_map(held->map, charted, chart).is_ok() ||
        !(chart->stats.stretch_l2 <= kHoldStretchGrowth * held->map->stretch_l2))
      return Hold::kNo;
    return int(seg_images.size()) >= opt.gop ? Hold::kSegmentStart : Hold::kYes;
  }

  // The chart of a frame that is not held: `first` and the fresh-cut rules.
  Status chart_as_usual(Job* jp, bool reuse, FirstChart first, enc::ChartResult* out) {
    Job& job = *jp;
    Status cs = std::move(first.status);
    enc::ChartResult chart = std::move(first.chart);
    if (!cs.is_ok() && reuse) {
      // The previous frame's interval allocation may not fit this frame: start a fresh layout.
      chart = enc::ChartResult();
      cs = enc::chart_frame(job.mesh, job.cut, chart_options, nullptr, &chart);
      job.stats.layout_change = "chart";
    } else if (cs.is_ok() && chart.stats.allocation_reused && !recent_stretch.empty() &&
               chart.stats.stretch_l2 > kStretchJump * recent_stretch.back()) {
      // The kept allocation no longer suits this frame's path lengths (a branch node slid along
      // the cut). A fresh layout costs an IDR and a jump of the geometry image, not quality.
      enc::ChartResult fresh;
      if (enc::chart_frame(job.mesh, job.cut, chart_options, nullptr, &fresh).is_ok() &&
          fresh.stats.stretch_l2 * kFreshGain < chart.stats.stretch_l2) {
        chart = std::move(fresh);
        job.stats.layout_change = "stretch";
      }
    }
    // A cut kept from earlier frames can route a path where the map folds or is squeezed
    // (samba-fixed1000 frames 145-148: 8-29 flipped triangles, stretch 28-145, lossless Hausdorff
    // 5.9% of the diagonal; a fresh cut of the same frames: stretch 1.9, no flip). Such a frame
    // is cut afresh and the fresh cut kept if it folds less, or as little and is kRecutGain less
    // stretched, and followed by the next frames (track_builder): a new layout against a badly
    // sampled frame.
    const bool folded = opt.fresh_cut_flips > 0 && chart.stats.flipped >= opt.fresh_cut_flips;
    const double usual = usual_stretch();
    const bool squeezed = opt.fresh_cut_stretch > 0 && usual > 0 &&
                          chart.stats.stretch_l2 > opt.fresh_cut_stretch * usual;
    if (cs.is_ok() && opt.temporal && (folded || squeezed)) {
      take_fresh_cut(
          &job, false, folded ? "fold" : "squeeze", &chart,
          [](const enc::ChartStats& alt, const enc::ChartStats& now) {
            return alt.flipped < now.flipped ||
                   (alt.flipped == now.flipped && alt.stretch_l2 * kRecutGain < now.stretch_l2);
          });
    }
    // A refined frame whose map still folds is cut and charted as given, kept if it folds less
    // and followed like a fresh cut. An uncut limb (no extremity at its tip) is squeezed
    // exponentially by the plain map; refined, its rings squeeze past what the solver resolves
    // (the largest piece of tvmc-dancer: stretch 1e24 as given, 172 flipped triangles refined).
    if (cs.is_ok() && job.refined() && opt.fresh_cut_flips > 0 &&
        chart.stats.flipped >= opt.fresh_cut_flips) {
      take_fresh_cut(&job, true, "unrefined", &chart,
                     [](const enc::ChartStats& alt, const enc::ChartStats& now) {
                       return alt.flipped < now.flipped;
                     });
    }
    GIV_RETURN_IF_ERROR(with_context(cs, job.frame, job.name, "chart"));
    if (reuse && job.stats.layout_change.empty() && !chart.stats.allocation_reused)
      job.stats.layout_change = "walk";
    *out = std::move(chart);
    return Status::ok();
  }

  // The rest of the chart stage, held or not: checks, statistics, segment bookkeeping.
  Status chart_done(Job job, bool reuse, double seconds_chart, enc::ChartResult chart) {
    recent_stretch.push_back(chart.stats.stretch_l2);
    if (recent_stretch.size() > kRecentFrames) recent_stretch.pop_front();
    if (chart.images.size() != opt.tiers.size() || chart.layout.tiers.size() != opt.tiers.size()) {
      return Status(StatusCode::kInternal, "frame " + std::to_string(job.frame) +
                                               ": chart returned the wrong number of tiers");
    }
    for (size_t t = 0; t < opt.tiers.size(); ++t) {
      const size_t n = size_t(opt.tiers[t]);
      if (chart.images[t].n != opt.tiers[t] || chart.images[t].xyz.size() != n * n * 3) {
        return Status(StatusCode::kInternal, "chart image of the wrong size");
      }
      for (float v : chart.images[t].xyz) {
        if (!std::isfinite(v)) {
          return Status(StatusCode::kInternal, "frame " + std::to_string(job.frame) + " (" +
                                                   job.name +
                                                   "): non-finite geometry image sample");
        }
      }
    }
    if (opt.temporal) {
      allocation = chart.allocation;
      have_allocation = true;
    }
    job.stats.seconds_chart = seconds_chart;
    job.stats.stretch = chart.stats.stretch_l2;
    job.stats.flipped = chart.stats.flipped;
    job.stats.unfilled = chart.stats.unfilled;
    job.stats.resample_error = chart.stats.resample_error;
    job.stats.temporal_mse_8bit = prev_tier0 ? temporal_mse_8bit(chart.images[0], *prev_tier0) : -1;
    prev_tier0 = chart.images[0];
    summary.seconds_chart += job.stats.seconds_chart;

    // Segment boundaries: gop reached or a different layout.
    const bool layout_differs = !seg_images.empty() && !same_layout(chart.layout, seg_layout);
    if (!seg_images.empty() && (int(seg_images.size()) >= opt.gop || layout_differs)) {
      GIV_RETURN_IF_ERROR(flush_segment());
    }
    if (seg_images.empty()) {
      seg_first_frame = job.frame;
      if (!have_last_layout || !same_layout(chart.layout, last_layout)) {
        last_layout = chart.layout;
        last_layout.id = next_layout_id++;
        have_last_layout = true;
        job.stats.new_layout = true;
        if (summary.layouts == 0) job.stats.layout_change = "first";
        if (job.stats.layout_change.empty())
          job.stats.layout_change = reuse ? "other" : (opt.temporal ? "gop" : "baseline");
        ++summary.layouts;
      }
      seg_layout = last_layout;
    }
    if (!job.stats.new_layout) job.stats.layout_change.clear();
    seg_images.push_back(std::move(chart.images));
    job.stats.seconds_total += job.stats.seconds_chart;
    if (opt.progress) opt.progress(job.stats);
    return Status::ok();
  }

  // Cuts the frame (as given when `as_given`, else as refined) from scratch with fresh_builder and
  // charts it. If better(new chart's stats, current chart's stats), the frame takes that mesh, cut
  // and chart, and with temporal priors the next frames follow the new cut (track_builder).
  template <class Better>
  void take_fresh_cut(Job* job, bool as_given, const char* change, enc::ChartResult* chart,
                      Better better) {
    const enc::TriMesh& mesh = as_given ? job->unrefined : job->mesh;
    enc::CutGraph cut;
    enc::CutGraphStats cgs;
    enc::ChartResult alt;
    fresh_builder->reset();
    if (!fresh_builder->build(mesh, &cut, &cgs).is_ok() ||
        !enc::chart_frame(mesh, cut, chart_options, nullptr, &alt).is_ok() ||
        !better(alt.stats, chart->stats)) {
      return;
    }
    *chart = std::move(alt);
    if (as_given) {
      job->mesh = std::exchange(job->unrefined, enc::TriMesh());
      job->midpoint_of.clear();
    }
    job->cut = std::move(cut);
    set_cut_stats(job->mesh, job->cut, &job->stats);
    job->stats.layout_change = change;
    if (opt.temporal) {
      std::swap(track_builder, fresh_builder);
      std::lock_guard<std::mutex> g(mu);
      ++cut_gen;
    }
  }

  // Cuts a frame again with track_builder (the followed fresh cut), as add_frame does.
  Status recut(Job* job) {
    const Clock::time_point t0 = Clock::now();
    enc::CutGraphStats cgs;
    GIV_RETURN_IF_ERROR(
        with_context(cut_frame(track_builder.get(), true, job->mesh, &job->cut, &cgs), job->frame,
                     job->name, "cut graph"));
    job->cut_gen = cut_gen;
    job->stats.layout_change = cgs.structure_changed ? "structure:" + cgs.change : "";
    set_cut_stats(job->mesh, job->cut, &job->stats);
    job->stats.seconds_cut_graph += since(t0);
    job->stats.seconds_total += since(t0);
    return Status::ok();
  }

  // Before the cut stage cuts a frame: takes track_builder over when a fresh cut is followed,
  // once every earlier frame is committed (track_builder has then cut them all).
  void follow_fresh_cut() {
    std::unique_lock<std::mutex> l(mu);
    if (builder_gen == cut_gen) return;
    cv.wait(l, [this] { return (window.empty() && !committing) || !error.is_ok(); });
    if (!error.is_ok()) return;
    std::swap(builder, track_builder);
    builder_gen = cut_gen;
  }

  // Quantizes the open segment with one origin/extent, codes every tier, writes the segment.
  Status flush_segment() {
    if (seg_images.empty()) return Status::ok();
    const Clock::time_point t0 = Clock::now();
    const int frames = int(seg_images.size());
    float lo[3], hi[3];
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::numeric_limits<float>::max();
      hi[c] = std::numeric_limits<float>::lowest();
    }
    for (const auto& fr : seg_images) {
      for (const auto& im : fr) {
        for (size_t i = 0; i < im.xyz.size(); i += 3) {
          for (int c = 0; c < 3; ++c) {
            lo[c] = std::min(lo[c], im.xyz[i + c]);
            hi[c] = std::max(hi[c], im.xyz[i + c]);
          }
        }
      }
    }
    const double side =
        std::max({double(hi[0]) - lo[0], double(hi[1]) - lo[1], double(hi[2]) - lo[2]});
    float extent = float(side);
    if (double(extent) < side) extent = std::nextafter(extent, std::numeric_limits<float>::max());
    if (!(extent > 0) || !std::isfinite(extent)) extent = 1.0f;
    const int bits = opt.bit_depth;
    const int qmax = (1 << bits) - 1;
    const float step = extent / float(qmax);  // exactly as the decoder computes it

    // Quantize: per sample the q whose float reconstruction origin + float(q) * step is closest.
    auto quantize = [&](float p, float origin) -> uint16_t {
      const double guess = (double(p) - double(origin)) / double(step);
      long q0 = std::lround(guess);
      long best = std::clamp<long>(q0, 0, qmax);
      float best_err = std::fabs((origin + float(best) * step) - p);
      for (long q = q0 - 1; q <= q0 + 1; q += 2) {
        if (q < 0 || q > qmax) continue;
        const float prod = float(q) * step;  // separate rounding steps, as in the decoder
        const float err = std::fabs((origin + prod) - p);
        if (err < best_err) {
          best_err = err;
          best = q;
        }
      }
      return uint16_t(best);
    };

    writer::SegmentData seg;
    seg.header.frame_count = uint32_t(frames);
    seg.header.layout_id = seg_layout.id;
    seg.layout = seg_layout;
    fmt::FrameRecord rec;
    rec.layout_id = seg_layout.id;
    rec.origin[0] = lo[0];
    rec.origin[1] = lo[1];
    rec.origin[2] = lo[2];
    rec.extent = extent;
    seg.records.assign(size_t(frames), rec);
    seg.access_units.resize(opt.tiers.size());
    seg.idr.resize(opt.tiers.size());

    enc::H264Options h;
    h.bit_depth = bits;
    h.rate = opt.rate == EncoderOptions::Rate::kQp    ? enc::H264Options::Rate::kQp
             : opt.rate == EncoderOptions::Rate::kCrf ? enc::H264Options::Rate::kCrf
                                                      : enc::H264Options::Rate::kBitrate;
    h.qp = opt.qp;
    h.crf = opt.crf;
    h.bitrate_kbps = opt.bitrate_kbps;
    h.lossless = opt.lossless;
    h.preset = opt.preset;
    h.mb_offset_strength = opt.mb_qp_offset_strength;
    h.fps_num = int(opt.fps_num);
    h.fps_den = int(opt.fps_den);
    h.threads = 1;
    h.b_frames = kBFrames;
    seg.frame_of_au.resize(opt.tiers.size());
    for (size_t t = 0; t < opt.tiers.size(); ++t) {
      const int n = opt.tiers[t];
      std::vector<enc::PlanarImage> planes(static_cast<size_t>(frames));
      std::vector<const enc::PlanarImage*> ptrs;
      for (int f = 0; f < frames; ++f) {
        enc::PlanarImage& pi = planes[size_t(f)];
        pi.width = pi.height = n;
        const auto& xyz = seg_images[size_t(f)][t].xyz;
        for (int c = 0; c < 3; ++c) {
          pi.plane[c].resize(size_t(n) * n);
          for (size_t i = 0; i < size_t(n) * n; ++i)
            pi.plane[c][i] = quantize(xyz[i * 3 + c], lo[c]);
        }
        ptrs.push_back(&pi);
      }
      h.width = h.height = n;
      if (!opt.tier_qp.empty()) h.qp = opt.tier_qp[t];
      if (!opt.tier_crf.empty()) h.crf = opt.tier_crf[t];
      if (!opt.tier_bitrate_kbps.empty()) h.bitrate_kbps = opt.tier_bitrate_kbps[t];
      std::vector<enc::AccessUnit> aus;
      GIV_RETURN_IF_ERROR(enc::encode_gop(h, ptrs, &aus));
      for (auto& au : aus) {
        seg.frame_of_au[t].push_back(uint32_t(au.frame));
        seg.idr[t].push_back(au.idr ? 1 : 0);
        seg.access_units[t].push_back(std::move(au.bytes));
      }
    }
    if (!writer.write_segment(seg)) {
      return Status(
          StatusCode::kIoError,
          "writing segment at frame " + std::to_string(seg_first_frame) + ": " + writer.error());
    }
    ++summary.segments;
    summary.seconds_video += since(t0);
    seg_images.clear();
    return Status::ok();
  }
};

Encoder::Encoder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Encoder::~Encoder() = default;

StatusOr<std::unique_ptr<Encoder>> Encoder::create(const EncoderOptions& o, Sink sink,
                                                   Patch patch) {
  auto bad = [](const std::string& m) {
    return Status(StatusCode::kInvalidArgument, "encoder: " + m);
  };
  if (o.tiers.empty() || o.tiers.size() > fmt::kMaxTiers) return bad("1 to 8 tiers");
  for (int n : o.tiers) {
    if (n < int(fmt::kMinGridSize) || n > int(fmt::kMaxGridSize)) {
      return bad("tier grid size " + std::to_string(n) + " outside [3, 4096]");
    }
  }
  if (o.bit_depth != 8 && o.bit_depth != 10) return bad("bit depth must be 8 or 10");
  if (o.gop < 1) return bad("gop must be >= 1");
  if (!(o.mb_qp_offset_strength >= 0 && o.mb_qp_offset_strength <= 20)) {
    return bad("mb_qp_offset_strength in [0, 20]");
  }
  if (o.stretch_iterations < 0 || o.stretch_iterations > 64) {
    return bad("stretch_iterations in [0, 64]");
  }
  if (!(o.track_radius >= 0 && o.track_radius <= 16)) {
    return bad("track_radius in [0, 16]");
  }
  if (o.refine_vertices < 0 || o.refine_vertices > (1 << 20)) {
    return bad("refine_vertices in [0, 1048576]");
  }
  if (o.fps_num == 0 || o.fps_den == 0) return bad("fps must be positive");
  if (!o.lossless) {
    if (o.rate == EncoderOptions::Rate::kQp && (o.qp < 0 || o.qp > 51)) return bad("qp in [0, 51]");
    if (o.rate == EncoderOptions::Rate::kCrf && !(o.crf >= 0 && o.crf <= 51))
      return bad("crf in [0, 51]");
    if (o.rate == EncoderOptions::Rate::kBitrate && o.bitrate_kbps <= 0) return bad("bitrate > 0");
  }
  // Per-tier rates: one entry per tier, each checked as the single value is (also when another
  // mode is chosen: a bad value is a caller's bug either way).
  const auto per_tier_size_ok = [&](size_t n) { return n == 0 || n == o.tiers.size(); };
  if (!per_tier_size_ok(o.tier_qp.size()) || !per_tier_size_ok(o.tier_crf.size()) ||
      !per_tier_size_ok(o.tier_bitrate_kbps.size())) {
    return bad("tier_qp, tier_crf and tier_bitrate_kbps: empty or one entry per tier");
  }
  for (int q : o.tier_qp)
    if (q < 0 || q > 51) return bad("tier_qp: each in [0, 51]");
  for (double c : o.tier_crf)
    if (!(c >= 0 && c <= 51)) return bad("tier_crf: each in [0, 51]");
  for (int b : o.tier_bitrate_kbps)
    if (b <= 0) return bad("tier_bitrate_kbps: each > 0");
  if (!sink) return bad("no sink");
  {  // Fail early on an unusable x264 configuration (preset name, bit depth).
    enc::H264Options h;
    h.width = h.height = o.tiers[0];
    h.bit_depth = o.bit_depth;
    h.preset = o.preset;
    auto probe = enc::H264Encoder::create(h);
    if (!probe.is_ok()) return probe.status();
  }

  auto impl = std::make_unique<Impl>(o, std::move(sink), std::move(patch));
  enc::CutGraphOptions cg;
  cg.temporal = o.temporal;
  cg.threads = std::max(1, o.threads);
  cg.rotation_period = o.gop;
  impl->builder = std::make_unique<enc::CutGraphBuilder>(cg);
  impl->fresh_builder = std::make_unique<enc::CutGraphBuilder>(cg);
  impl->track_builder = std::make_unique<enc::CutGraphBuilder>(cg);
  impl->chart_options.grid_sizes = o.tiers;
  impl->chart_options.stretch_iterations = o.stretch_iterations;

  fmt::SequenceHeader seq;
  seq.fps_num = o.fps_num;
  seq.fps_den = o.fps_den;
  seq.frame_count = o.frame_count_hint > 0 ? o.frame_count_hint : fmt::kUnknownCount;
  for (int n : o.tiers) {
    fmt::TierInfo ti;
    ti.grid_size = uint16_t(n);
    ti.bit_depth = uint8_t(o.bit_depth);
    seq.tiers.push_back(ti);
  }
  if (!impl->writer.begin(seq)) {
    return Status(StatusCode::kIoError, "encoder: writing the header: " + impl->writer.error());
  }
  impl->summary.tier_bytes.assign(o.tiers.size(), 0);
  if (o.threads >= 2) impl->start_workers(o.threads);
  return std::unique_ptr<Encoder>(new Encoder(std::move(impl)));
}

Status Encoder::add_frame(const enc::TriMesh& mesh, const std::string& source_name) {
  Impl& m = *impl_;
  GIV_RETURN_IF_ERROR(m.sticky());
  if (m.finished) return Status(StatusCode::kInvalidArgument, "encoder: add_frame after finish");
  const Clock::time_point t0 = Clock::now();
  Job job;
  job.frame = m.next_frame;
  job.name = source_name;
  enc::ValidationOptions vo;
  vo.keep_largest_component = m.opt.largest_component;
  enc::ValidationReport report;
  const enc::TriMesh* input = &mesh;
  enc::TriMesh conditioned;
  if (m.opt.condition) {
    enc::ConditionOptions co;
    co.weld_tolerance = m.opt.weld_tolerance;
    enc::ConditionReport cr;
    Status cs = enc::condition_mesh(mesh, source_name, co, &conditioned, &cr);
    if (cs.is_ok()) {
      input = &conditioned;
      auto& c = job.stats.conditioning;
      c.welded_vertices = cr.welded_vertices;
      c.degenerate_faces = cr.degenerate_faces;
      c.duplicate_faces = cr.duplicate_faces;
      c.nonmanifold_edges = cr.nonmanifold_edges;
      c.split_vertices = cr.split_vertices;
      c.flipped_faces = cr.flipped_faces;
      c.orientation_cuts = cr.orientation_cuts;
    }  // else: validation names the defect (bad indices, non-finite coordinates)
  }
  Status s = enc::validate_mesh(*input, source_name, vo, &job.mesh, &report);
  if (!s.is_ok()) {
    s = Status(s.code(), "frame " + std::to_string(job.frame) + ": " + s.message());
    m.set_error(s);
    return s;
  }
  for (const auto& w : report.warnings)
    job.stats.warnings += (job.stats.warnings.empty() ? "" : "; ") + w;
  job.stats.vertices = int(job.mesh.V.size());
  job.stats.faces = int(job.mesh.F.size());
  if (int(job.mesh.V.size()) < m.opt.refine_vertices) {
    enc::TriMesh given = job.mesh;
    if (enc::refine_longest_edges(&job.mesh, m.opt.refine_vertices, &job.midpoint_of) > 0)
      job.unrefined = std::move(given);
  }
  {
    const enc::TriMesh& in = job.input();
    job.hold_candidate = m.opt.hold_map && m.opt.temporal && in.V.size() == m.prev_input_vertices &&
                         in.F == m.prev_input_faces;
    m.prev_input_faces = in.F;
    m.prev_input_vertices = in.V.size();
  }

  if (m.opt.temporal) m.follow_fresh_cut();
  job.cut_gen = m.builder_gen;
  const Clock::time_point t1 = Clock::now();
  if (!m.opt.temporal) m.builder->reset();  // baseline: every frame cut from scratch
  enc::CutGraphStats cgs;
  s = with_context(cut_frame(m.builder.get(), m.opt.temporal, job.mesh, &job.cut, &cgs), job.frame,
                   source_name, "cut graph");
  if (!s.is_ok()) {
    m.set_error(s);
    return s;
  }
  const double t_cut = since(t1);
  FrameStats& st = job.stats;
  if (cgs.structure_changed)  // baseline mode builds every frame afresh: no cause to report
    st.layout_change = m.opt.temporal ? "structure:" + cgs.change : "baseline";
  st.frame = job.frame;
  st.source_name = source_name;
  set_cut_stats(job.mesh, job.cut, &st);
  st.seconds_features = cgs.seconds_mu + cgs.seconds_features + cgs.seconds_match;
  st.seconds_cut_graph = std::max(0.0, t_cut - st.seconds_features);
  st.seconds_total = since(t0);
  m.summary.seconds_features += t_cut;
  ++m.next_frame;
  s = m.submit(std::move(job));
  if (!s.is_ok()) m.set_error(s);
  return s;
}

Status Encoder::finish() {
  Impl& m = *impl_;
  if (m.finished) return m.sticky();
  m.finished = true;
  m.stop_workers();
  GIV_RETURN_IF_ERROR(m.sticky());
  Status s = m.flush_segment();
  if (s.is_ok() && !m.writer.finish(true)) {
    s = Status(StatusCode::kIoError, "encoder: finishing the file: " + m.writer.error());
  }
  if (!s.is_ok()) {
    m.set_error(s);
    return s;
  }
  m.summary.frames = m.next_frame;
  m.summary.total_bytes = m.writer.bytes_written();
  const auto& tb = m.writer.tier_bytes();
  for (size_t t = 0; t < tb.size() && t < m.summary.tier_bytes.size(); ++t)
    m.summary.tier_bytes[t] = tb[t];
  m.summary.seconds = since(m.t_start);
  return Status::ok();
}

const EncoderSummary& Encoder::summary() const {
  return impl_->summary;
}

}  // namespace giv
