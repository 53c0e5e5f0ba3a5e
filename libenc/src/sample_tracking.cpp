#include "sample_tracking.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace giv::enc {
namespace {

// The flow is solved in kRelinearizations Gauss-Newton steps of kSweeps SOR sweeps each (over-
// relaxation kOverRelaxation: plain Gauss-Seidel converges too slowly under this much smoothing,
// and the better converged flow codes smaller: samba-fixed1000 at 60 sweeps 142,884 -> 138,498 B).
// kSmoothness weighs |grad u|^2 against the data term, relative to the mean squared derivative of
// the surface in the parameter domain (so it is scale-free): a smooth flow keeps the sampling
// regular. Samba-fixed1000 / samba-mixed, 128 tier, qp 30, radius 4 (bytes / mean Hausdorff; with
// Gauss-Seidel and the exact derivative): 5: 141,826 / 0.0145, 178,667 / 0.0150; 20: 142,884 /
// 0.0142, 179,902 / 0.0141; off: 158,539 / 0.0147, 196,798 / 0.0140. Fewer steps or sweeps code
// larger (samba-fixed1000, Gauss-Seidel: 2 x 20 151,614 B, 3 x 20 148,781, 1 x 60 149,824).
constexpr int kRelinearizations = 3;
constexpr int kSweeps = 60;
// A flow seeded from a smaller tier's is already near its optimum: one step of 30 sweeps.
// samba-fixed1000, tiers 256,128,64, qp 30 (bytes / mean Hausdorff at 256 / at 64): unseeded 3 x 60
// 540,047 / 0.01027 / 0.0209; seeded 1 x 30 541,506 / 0.01024 / 0.0207; 2 x 20 540,466 / 0.01032 /
// 0.0206; 1 x 15 544,360 / 0.01039 / 0.0210. Encoding 51.6 -> 44.6 s of CPU (untracked: 39.5).
constexpr int kSeededRelinearizations = 1;
constexpr int kSeededSweeps = 30;
constexpr double kOverRelaxation = 1.8;
constexpr double kSmoothness = 20;

// Parameter triangles binned by the unit cells their bounding boxes overlap (CSR over cells), for
// point location in the parameter domain.
class TriangleGrid {
 public:
  TriangleGrid(const CutMesh& cm, const std::vector<Eigen::Vector2d>& uv, int n)
      : cm_(cm), uv_(uv), cells_(std::max(1, n - 1)) {
    // Per face: the inverse of its parameter edge matrix (parameter point -> barycentrics);
    // degenerate faces are never located.
    to_bary_.resize(cm.F.size());
    usable_.assign(cm.F.size(), 0);
    for (size_t f = 0; f < cm.F.size(); ++f) {
      const auto& t = cm.F[f];
      Eigen::Matrix2d m;
      m.col(0) = uv[t[1]] - uv[t[0]];
      m.col(1) = uv[t[2]] - uv[t[0]];
      if (!(std::abs(m.determinant()) > 1e-14) || !m.allFinite()) continue;
      usable_[f] = 1;
      to_bary_[f] = m.inverse();
    }
    begin_.assign(size_t(cells_) * cells_ + 1, 0);
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<int> fill;
      if (pass == 1) {
        for (size_t c = 1; c < begin_.size(); ++c) begin_[c] += begin_[c - 1];
        items_.resize(size_t(begin_.back()));
        fill.assign(begin_.begin(), begin_.end() - 1);
      }
      for (size_t f = 0; f < cm.F.size(); ++f) {
        if (!usable_[f]) continue;  // also keeps a non-finite face from spanning every cell
        const auto& t = cm.F[f];
        const Eigen::Vector2d &a = uv[t[0]], &b = uv[t[1]], &c = uv[t[2]];
        const int x0 = clamp_cell(std::floor(std::min({a.x(), b.x(), c.x()}))),
                  x1 = clamp_cell(std::floor(std::max({a.x(), b.x(), c.x()}))),
                  y0 = clamp_cell(std::floor(std::min({a.y(), b.y(), c.y()}))),
                  y1 = clamp_cell(std::floor(std::max({a.y(), b.y(), c.y()})));
        for (int y = y0; y <= y1; ++y)
          for (int x = x0; x <= x1; ++x) {
            const size_t cell = size_t(y) * cells_ + x;
            if (pass == 0)
              ++begin_[cell + 1];
            else
              items_[size_t(fill[cell]++)] = int(f);
          }
      }
    }
  }

  // The triangle containing parameter point p (the most interior one on shared edges) and its
  // barycentric coordinates; false if no triangle covers p.
  bool locate(const Eigen::Vector2d& p, int* face, Eigen::Vector3d* bary) const {
    const size_t cell =
        size_t(clamp_cell(std::floor(p.y()))) * cells_ + size_t(clamp_cell(std::floor(p.x())));
    double best = -1e-9;
    bool found = false;
    for (int k = begin_[cell]; k < begin_[cell + 1]; ++k) {
      const int f = items_[size_t(k)];
      if (!usable_[size_t(f)]) continue;
      const Eigen::Vector2d l12 = to_bary_[size_t(f)] * (p - uv_[cm_.F[size_t(f)][0]]);
      const double l0 = 1.0 - l12.x() - l12.y();
      const double m = std::min({l0, l12.x(), l12.y()});
      if (m >= best) {
        best = m;
        *face = f;
        *bary = Eigen::Vector3d(l0, l12.x(), l12.y());
        found = true;
      }
    }
    return found;
  }

 private:
  // Clamped before the conversion: a non-finite or huge coordinate (a failed map, which the
  // encoder rejects after tracking) must not reach int().
  int clamp_cell(double c) const {
    if (!(c >= 0)) return 0;
    return c >= double(cells_ - 1) ? cells_ - 1 : int(c);
  }

  const CutMesh& cm_;
  const std::vector<Eigen::Vector2d>& uv_;
  int cells_;
  std::vector<int> begin_, items_;
  std::vector<Eigen::Matrix2d> to_bary_;
  std::vector<char> usable_;
};

}  // namespace

void track_samples(const CutMesh& cm, const std::vector<Eigen::Vector2d>& uv,
                   const GeometryImage& prev, double radius, GeometryImage* img, TrackStats* stats,
                   const TrackFlow* init, TrackFlow* out) {
  *stats = TrackStats();
  const int n = img->n;
  if (prev.n != n || prev.xyz.size() != img->xyz.size() || n < 3 || !(radius > 0)) return;
  const TriangleGrid grid(cm, uv, n);
  const size_t nn = size_t(n) * n;
  auto at3 = [](const std::vector<float>& v, size_t i) {
    return Eigen::Vector3d(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  };
  // The warped image w: the surface at g + u(g) for every interior grid point g that is on the map
  // (ok); u is 0 elsewhere, the border included.
  std::vector<Eigen::Vector3d> w(nn);
  std::vector<char> ok(nn, 0);
  // The surface at parameter point p; false off the map.
  auto evaluate = [&](const Eigen::Vector2d& p, Eigen::Vector3d* out) {
    int face;
    Eigen::Vector3d l;
    if (!grid.locate(p, &face, &l)) return false;
    const auto& t = cm.F[size_t(face)];
    *out = l[0] * cm.V[t[0]] + l[1] * cm.V[t[1]] + l[2] * cm.V[t[2]];
    return true;
  };
  // The derivative of the surface in the parameter domain, by central differences of the fresh
  // image at each grid point, kept for every step. The exact derivative (the affine map of the
  // triangle under g + u) jumps at creases, and the steps then gather samples onto convex crease
  // lines: tvmc-pent (flat faces, 90-degree edges), 128 tier, qp 30, mean Hausdorff 0.0116
  // untracked, 0.0125 exact, 0.0122 central; Samba-fixed1000 and -mixed are within 1% either way.
  std::vector<Eigen::Matrix<double, 3, 2>> jac(nn);
  double trace = 0;
  int count = 0;
  for (int y = 1; y < n - 1; ++y)
    for (int x = 1; x < n - 1; ++x) {
      const size_t i = size_t(y) * n + x;
      ok[i] = evaluate(Eigen::Vector2d(x, y), &w[i]);
      if (!ok[i]) continue;
      jac[i].col(0) = 0.5 * (at3(img->xyz, i + 1) - at3(img->xyz, i - 1));
      jac[i].col(1) = 0.5 * (at3(img->xyz, i + size_t(n)) - at3(img->xyz, i - size_t(n)));
      trace += jac[i].squaredNorm();
      ++count;
    }
  if (count == 0) return;
  const double alpha = kSmoothness * trace / count;
  // Per point, as plain arrays for the sweeps: the update u = c + K * (sum of the 4 neighbours' u),
  // K = alpha (J^T J + 4 alpha I)^-1 symmetric (k00, k01, k11, the same at every step since J is
  // kept), clamped to [lo, hi] (the window inside the square; 0 off the map and on the border).
  std::vector<double> ux(nn, 0), uy(nn, 0), u0x(nn, 0), u0y(nn, 0), cx(nn, 0), cy(nn, 0),
      k00(nn, 0), k01(nn, 0), k11(nn, 0), lox(nn, 0), hix(nn, 0), loy(nn, 0), hiy(nn, 0);
  std::vector<Eigen::Matrix2d> inv(nn);
  for (int y = 1; y < n - 1; ++y)
    for (int x = 1; x < n - 1; ++x) {
      const size_t i = size_t(y) * n + x;
      if (!ok[i]) continue;
      lox[i] = std::max(-radius, -double(x)), hix[i] = std::min(radius, double(n - 1 - x));
      loy[i] = std::max(-radius, -double(y)), hiy[i] = std::min(radius, double(n - 1 - y));
      const Eigen::Matrix2d jtj = jac[i].transpose() * jac[i];
      inv[i] = (jtj + 4 * alpha * Eigen::Matrix2d::Identity()).inverse();
      k00[i] = alpha * inv[i](0, 0), k01[i] = alpha * inv[i](0, 1), k11[i] = alpha * inv[i](1, 1);
    }
  const bool seeded = init && init->n >= 2 && init->ux.size() == size_t(init->n) * init->n &&
                      init->uy.size() == init->ux.size();
  if (seeded) {
    // Bilinear resampling of the other grid's flow, scaled to this grid's units; a point whose
    // seeded position is off the map starts at zero.
    const int m = init->n;
    const double s = double(m - 1) / (n - 1), k = double(n - 1) / (m - 1);
    for (int y = 1; y < n - 1; ++y)
      for (int x = 1; x < n - 1; ++x) {
        const size_t i = size_t(y) * n + x;
        if (!ok[i]) continue;
        const double cx0 = x * s, cy0 = y * s;
        const int x0 = std::min(int(cx0), m - 2), y0 = std::min(int(cy0), m - 2);
        const double fx = cx0 - x0, fy = cy0 - y0;
        auto bil = [&](const std::vector<double>& v) {
          const size_t j = size_t(y0) * m + x0;
          return (1 - fy) * ((1 - fx) * v[j] + fx * v[j + 1]) +
                 fy * ((1 - fx) * v[j + size_t(m)] + fx * v[j + size_t(m) + 1]);
        };
        const double vx = std::clamp(k * bil(init->ux), lox[i], hix[i]);
        const double vy = std::clamp(k * bil(init->uy), loy[i], hiy[i]);
        Eigen::Vector3d p;
        if (evaluate(Eigen::Vector2d(x + vx, y + vy), &p)) ux[i] = vx, uy[i] = vy, w[i] = p;
      }
  }
  const int relin = seeded ? kSeededRelinearizations : kRelinearizations;
  const int sweeps = seeded ? kSeededSweeps : kSweeps;
  for (int o = 0; o < relin; ++o) {
    // Linearized at the current flow u0, per point: |r + J (u - u0)|^2 + alpha * sum over the 4
    // neighbours of |u - u_nb|^2.
    u0x = ux, u0y = uy;
    for (size_t i = 0; i < nn; ++i) {
      if (!ok[i]) continue;
      const Eigen::Vector2d u0(u0x[i], u0y[i]);
      const Eigen::Vector2d c = inv[i] * (jac[i].transpose() * jac[i] * u0 -
                                          jac[i].transpose() * (w[i] - at3(prev.xyz, i)));
      cx[i] = c.x(), cy[i] = c.y();
    }
    // Red-black SOR: the points of one colour do not depend on each other, so a sweep pipelines.
    for (int s = 0; s < sweeps; ++s)
      for (int colour = 0; colour < 2; ++colour)
        for (int y = 1; y < n - 1; ++y)
          for (int x = 1 + ((y + colour + 1) & 1); x < n - 1; x += 2) {
            const size_t i = size_t(y) * n + x;
            const double sx = ux[i - 1] + ux[i + 1] + ux[i - size_t(n)] + ux[i + size_t(n)];
            const double sy = uy[i - 1] + uy[i + 1] + uy[i - size_t(n)] + uy[i + size_t(n)];
            const double vx = cx[i] + k00[i] * sx + k01[i] * sy;
            const double vy = cy[i] + k01[i] * sx + k11[i] * sy;
            ux[i] = std::clamp(ux[i] + kOverRelaxation * (vx - ux[i]), lox[i], hix[i]);
            uy[i] = std::clamp(uy[i] + kOverRelaxation * (vy - uy[i]), loy[i], hiy[i]);
          }
    for (int y = 1; y < n - 1; ++y)
      for (int x = 1; x < n - 1; ++x) {
        const size_t i = size_t(y) * n + x;
        if (!ok[i]) continue;
        // Off the map (a fold, a grid point no triangle covers): back to where it was.
        if (!evaluate(Eigen::Vector2d(x + ux[i], y + uy[i]), &w[i])) ux[i] = u0x[i], uy[i] = u0y[i];
      }
  }
  if (out) {
    out->n = n;
    out->ux = ux;
    out->uy = uy;
  }
  double gain = 0;
  for (size_t i = 0; i < nn; ++i) {
    // A flow within rounding of zero (Eigen's isZero: every component at most 1e-12 grid units) is
    // no move: the sample keeps its fresh value.
    if (!ok[i] || Eigen::Vector2d(ux[i], uy[i]).isZero()) continue;
    const Eigen::Vector3d q = at3(prev.xyz, i);
    gain += (at3(img->xyz, i) - q).norm() - (w[i] - q).norm();
    for (int ch = 0; ch < 3; ++ch) img->xyz[3 * i + size_t(ch)] = float(w[i][ch]);
    ++stats->moved;
  }
  if (stats->moved > 0) stats->mean_gain = gain / stats->moved;
}

}  // namespace giv::enc
