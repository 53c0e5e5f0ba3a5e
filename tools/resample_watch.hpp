// giv encode's warning for a frame whose resampled error (FrameStats::resample_error: the largest
// distance from an input vertex to the nearest tier-0 sample, relative to the diagonal) is far
// above the frames' before it: a squeezed limb tip or a fold that a sequence-wide figure hides
// (issue 17: a genus-1 sequence's feet turned into spikes in one frame).
#ifndef GIV_TOOLS_RESAMPLE_WATCH_HPP
#define GIV_TOOLS_RESAMPLE_WATCH_HPP

#include <algorithm>
#include <cstdio>
#include <deque>
#include <string>
#include <vector>

namespace giv::cli {

// A frame spikes when its error exceeds kFactor times the median of the last (up to) 8 frames'
// and that median by kMargin of the diagonal, with at least 3 frames before it. Frames arrive in
// order (the encoder reports them as it commits them).
class ResampleWatch {
 public:
  static constexpr double kFactor = 3, kMargin = 0.004;
  // Returns a warning ("" if none) for the next frame's error.
  std::string add(double error) {
    std::string msg;
    if (recent_.size() >= 3) {
      std::vector<double> v(recent_.begin(), recent_.end());
      std::sort(v.begin(), v.end());
      const double med =
          v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
      if (error > kFactor * med && error > med + kMargin) {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "the samples miss the surface by %.4f of the diagonal, %.1fx the last "
                      "frames' %.4f (a squeezed or folded part of the chart)",
                      error, med > 0 ? error / med : 0.0, med);
        msg = buf;
      }
    }
    recent_.push_back(error);
    if (recent_.size() > 8) recent_.pop_front();
    return msg;
  }

 private:
  std::deque<double> recent_;
};

}  // namespace giv::cli

#endif  // GIV_TOOLS_RESAMPLE_WATCH_HPP
