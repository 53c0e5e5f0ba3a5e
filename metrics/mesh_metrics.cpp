#include "mesh_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <tuple>

namespace giv::metrics {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Vec3 sub(const Vec3& a, const Vec3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
Vec3 add(const Vec3& a, const Vec3& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
Vec3 mul(const Vec3& a, double s) {
  return {a[0] * s, a[1] * s, a[2] * s};
}
double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm2(const Vec3& a) {
  return dot(a, a);
}

// Ericson, Real-Time Collision Detection §5.1.5: closest point by Voronoi regions. Works for
// degenerate triangles as well (the region tests fall through to edges/vertices).
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double den = d1 - d3;
    return den > 0 ? add(a, mul(ab, d1 / den)) : a;
  }
  const Vec3 cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double den = d2 - d6;
    return den > 0 ? add(a, mul(ac, d2 / den)) : a;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double den = (d4 - d3) + (d5 - d6);
    return den > 0 ? add(b, mul(sub(c, b), (d4 - d3) / den)) : b;
  }
  const double sum = va + vb + vc;
  if (!(sum > 0)) {  // degenerate (collinear) triangle: best of the three edges
    auto seg = [&](const Vec3& s, const Vec3& t) {
      const Vec3 st = sub(t, s);
      const double l = norm2(st);
      const double u = l > 0 ? std::clamp(dot(sub(p, s), st) / l, 0.0, 1.0) : 0.0;
      return add(s, mul(st, u));
    };
    Vec3 best = seg(a, b);
    for (const Vec3& q : {seg(b, c), seg(c, a)})
      if (norm2(sub(p, q)) < norm2(sub(p, best))) best = q;
    return best;
  }
  const double v = vb / sum, w = vc / sum;
  return add(a, add(mul(ab, v), mul(ac, w)));
}

double box_dist2(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  double d = 0;
  for (int k = 0; k < 3; ++k) {
    const double e = p[k] < lo[k] ? lo[k] - p[k] : (p[k] > hi[k] ? p[k] - hi[k] : 0.0);
    d += e * e;
  }
  return d;
}

uint64_t splitmix64(uint64_t* state) {
  uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
double uniform01(uint64_t* state) {
  return (splitmix64(state) >> 11) * 0x1.0p-53;
}

double triangle_area(const Mesh& m, const std::array<int, 3>& f) {
  const Vec3 &a = m.V[f[0]], &b = m.V[f[1]], &c = m.V[f[2]];
  return 0.5 * std::sqrt(norm2(cross(sub(b, a), sub(c, a))));
}

}  // namespace

double bbox_diagonal(const Mesh& m) {
  if (m.V.empty()) return 0;
  Vec3 lo = m.V[0], hi = m.V[0];
  for (const Vec3& v : m.V)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], v[k]), hi[k] = std::max(hi[k], v[k]);
  return std::sqrt(norm2(sub(hi, lo)));
}

double bbox_max_side(const Mesh& m) {
  if (m.V.empty()) return 0;
  Vec3 lo = m.V[0], hi = m.V[0];
  for (const Vec3& v : m.V)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], v[k]), hi[k] = std::max(hi[k], v[k]);
  return std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
}

namespace {
Vec3 unit(const Vec3& v) {
  const double l = std::sqrt(norm2(v));
  return l > 0 ? mul(v, 1 / l) : Vec3{0, 0, 0};
}
}  // namespace

std::vector<Vec3> face_normals(const Mesh& m) {
  std::vector<Vec3> n(m.F.size());
  for (size_t i = 0; i < m.F.size(); ++i) {
    const Vec3 &a = m.V[m.F[i][0]], &b = m.V[m.F[i][1]], &c = m.V[m.F[i][2]];
    n[i] = unit(cross(sub(b, a), sub(c, a)));
  }
  return n;
}

std::vector<Vec3> vertex_normals(const Mesh& m) {
  std::vector<Vec3> n(m.V.size(), Vec3{0, 0, 0});
  for (const auto& f : m.F) {
    const Vec3 c = cross(sub(m.V[f[1]], m.V[f[0]]), sub(m.V[f[2]], m.V[f[0]]));
    for (int k = 0; k < 3; ++k) n[f[k]] = add(n[f[k]], c);
  }
  for (Vec3& v : n) v = unit(v);
  return n;
}

double surface_area(const Mesh& m) {
  double s = 0;
  for (const auto& f : m.F) s += triangle_area(m, f);
  return s;
}

TriangleBvh::TriangleBvh(const Mesh& mesh) {
  tris_.reserve(mesh.F.size());
  for (const auto& f : mesh.F) tris_.push_back({mesh.V[f[0]], mesh.V[f[1]], mesh.V[f[2]]});
  std::vector<Vec3> centroids(tris_.size());
  for (size_t i = 0; i < tris_.size(); ++i)
    centroids[i] = mul(add(tris_[i][0], add(tris_[i][1], tris_[i][2])), 1.0 / 3);
  order_.resize(tris_.size());
  std::iota(order_.begin(), order_.end(), 0);
  if (!tris_.empty()) {
    nodes_.reserve(2 * tris_.size());
    build(0, static_cast<int>(tris_.size()), centroids);
  }
}

int TriangleBvh::build(int begin, int end, std::vector<Vec3>& centroids) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.push_back({});
  Vec3 lo{kInf, kInf, kInf}, hi{-kInf, -kInf, -kInf};
  for (int i = begin; i < end; ++i)
    for (const Vec3& v : tris_[order_[i]])
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], v[k]), hi[k] = std::max(hi[k], v[k]);
  nodes_[id].lo = lo, nodes_[id].hi = hi;
  if (end - begin <= 4) {
    nodes_[id].begin = begin, nodes_[id].end = end;
    return id;
  }
  int axis = 0;
  const Vec3 ext = sub(hi, lo);
  if (ext[1] > ext[axis]) axis = 1;
  if (ext[2] > ext[axis]) axis = 2;
  const int mid = (begin + end) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](int x, int y) { return centroids[x][axis] < centroids[y][axis]; });
  const int l = build(begin, mid, centroids);
  const int r = build(mid, end, centroids);
  nodes_[id].left = l, nodes_[id].right = r;
  return id;
}

double TriangleBvh::distance(const Vec3& p) const {
  int face;
  return closest_face(p, &face);
}

double TriangleBvh::closest_face(const Vec3& p, int* face) const {
  *face = -1;
  if (nodes_.empty()) return kInf;
  double best = kInf;
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    if (box_dist2(p, n.lo, n.hi) >= best) continue;
    if (n.left < 0) {
      for (int i = n.begin; i < n.end; ++i) {
        const auto& t = tris_[order_[i]];
        const double d = norm2(sub(p, closest_on_triangle(p, t[0], t[1], t[2])));
        if (d < best) best = d, *face = order_[i];
      }
      continue;
    }
    // Visit the nearer child first (pushed last).
    const double dl = box_dist2(p, nodes_[n.left].lo, nodes_[n.left].hi);
    const double dr = box_dist2(p, nodes_[n.right].lo, nodes_[n.right].hi);
    if (dl < dr) {
      stack[top++] = n.right, stack[top++] = n.left;
    } else {
      stack[top++] = n.left, stack[top++] = n.right;
    }
  }
  return std::sqrt(best);
}

PointCloudIndex::PointCloudIndex(const std::vector<Vec3>& points) : pts_(points) {
  idx_.resize(pts_.size());
  std::iota(idx_.begin(), idx_.end(), 0);
  nodes_.reserve(pts_.size());
  if (!pts_.empty()) build(0, static_cast<int>(pts_.size()), 0);
}

int PointCloudIndex::build(int begin, int end, int depth) {
  if (begin >= end) return -1;
  const int axis = depth % 3;
  const int mid = (begin + end) / 2;
  std::nth_element(idx_.begin() + begin, idx_.begin() + mid, idx_.begin() + end,
                   [&](int x, int y) { return pts_[x][axis] < pts_[y][axis]; });
  const int id = static_cast<int>(nodes_.size());
  nodes_.push_back({idx_[mid], axis, -1, -1});
  const int l = build(begin, mid, depth + 1);
  const int r = build(mid + 1, end, depth + 1);
  nodes_[id].left = l, nodes_[id].right = r;
  return id;
}

void PointCloudIndex::query(int node, const Vec3& p, double* best, int* best_index) const {
  if (node < 0) return;
  const Node& n = nodes_[node];
  const Vec3& q = pts_[n.point];
  const double e = norm2(sub(p, q));
  if (e < *best) *best = e, *best_index = n.point;
  const double d = p[n.axis] - q[n.axis];
  // Near side first, so that the far side is usually pruned.
  query(d < 0 ? n.left : n.right, p, best, best_index);
  if (d * d < *best) query(d < 0 ? n.right : n.left, p, best, best_index);
}

double PointCloudIndex::squared_distance(const Vec3& p) const {
  double best;
  nearest(p, &best);
  return best;
}

int PointCloudIndex::nearest(const Vec3& p, double* d2) const {
  *d2 = kInf;
  int index = -1;
  if (!nodes_.empty()) query(0, p, d2, &index);
  return index;
}

std::vector<Vec3> sample_surface(const Mesh& m, int64_t total, uint64_t seed) {
  return sample_surface(m, total, seed, nullptr);
}

std::vector<Vec3> sample_surface(const Mesh& m, int64_t total, uint64_t seed,
                                 std::vector<int>* faces) {
  std::vector<Vec3> out;
  if (faces) faces->clear();
  const double area = surface_area(m);
  if (!(area > 0) || total <= 0) return out;
  out.reserve(static_cast<size_t>(total));
  double cum = 0;
  int64_t taken = 0;
  for (size_t i = 0; i < m.F.size(); ++i) {
    cum += triangle_area(m, m.F[i]);
    const int64_t upto = i + 1 == m.F.size()
                             ? total
                             : std::min<int64_t>(total, static_cast<int64_t>(total * (cum / area)));
    const int64_t k = upto - taken;
    taken = upto;
    if (k <= 0) continue;
    const Vec3 &a = m.V[m.F[i][0]], &b = m.V[m.F[i][1]], &c = m.V[m.F[i][2]];
    const Vec3 ab = sub(b, a), ac = sub(c, a);
    uint64_t state = seed ^ (0xd1b54a32d192ed03ull * (i + 1));
    const int g = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(k))));
    for (int64_t s = 0; s < k; ++s) {
      double u = (static_cast<double>(s % g) + uniform01(&state)) / g;
      double v = (static_cast<double>(s / g) + uniform01(&state)) / g;
      if (u + v > 1) u = 1 - u, v = 1 - v;
      out.push_back(add(a, add(mul(ab, u), mul(ac, v))));
      if (faces) faces->push_back(static_cast<int>(i));
    }
  }
  return out;
}

OneSided one_sided(const std::vector<Vec3>& area_samples, const std::vector<Vec3>& vertices,
                   const TriangleBvh& b, std::vector<int>* closest_faces) {
  OneSided r;
  double sum = 0, sum2 = 0;
  if (closest_faces) closest_faces->assign(area_samples.size(), -1);
  for (size_t i = 0; i < area_samples.size(); ++i) {
    const Vec3& p = area_samples[i];
    int face;
    const double d = b.closest_face(p, &face);
    if (closest_faces) (*closest_faces)[i] = face;
    sum += d, sum2 += d * d;
    r.max = std::max(r.max, d);
  }
  for (const Vec3& p : vertices) r.max = std::max(r.max, b.distance(p));
  r.samples = static_cast<int64_t>(area_samples.size());
  if (r.samples > 0) r.mean = sum / r.samples, r.rms = std::sqrt(sum2 / r.samples);
  return r;
}

double d1_mse(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  if (a.empty() || b.empty()) return kInf;
  const PointCloudIndex ia(a), ib(b);
  double ab = 0, ba = 0;
  for (const Vec3& p : a) ab += ib.squared_distance(p);
  for (const Vec3& p : b) ba += ia.squared_distance(p);
  return std::max(ab / a.size(), ba / b.size());
}

PointErrors point_errors(const std::vector<Vec3>& a, const std::vector<Vec3>& na,
                         const std::vector<Vec3>& b, const std::vector<Vec3>& nb) {
  PointErrors e;
  if (a.empty() || b.empty()) {
    e.d1_ab = e.d1_ba = e.d2_ab = e.d2_ba = kInf;
    return e;
  }
  const PointCloudIndex ia(a), ib(b);
  auto direction = [](const std::vector<Vec3>& x, const std::vector<Vec3>& y,
                      const std::vector<Vec3>& ny, const PointCloudIndex& iy, double* d1,
                      double* d2) {
    double s1 = 0, s2 = 0;
    for (const Vec3& p : x) {
      double q;
      const int j = iy.nearest(p, &q);
      s1 += q;
      const double proj = dot(sub(p, y[j]), ny[j]);
      s2 += proj * proj;
    }
    *d1 = s1 / x.size(), *d2 = s2 / x.size();
  };
  direction(a, b, nb, ib, &e.d1_ab, &e.d2_ab);
  direction(b, a, na, ia, &e.d1_ba, &e.d2_ba);
  return e;
}

namespace {
double angle_deg(const Vec3& u, const Vec3& v) {
  return std::atan2(std::sqrt(norm2(cross(u, v))), dot(u, v)) * (180 / M_PI);
}
}  // namespace

Report compare(const Mesh& a, const Mesh& b, const Options& o) {
  Report r;
  r.diag = bbox_diagonal(a);
  std::vector<int> fa, fb;
  const std::vector<Vec3> sa = sample_surface(a, o.samples, o.seed, &fa);
  const std::vector<Vec3> sb = sample_surface(b, o.samples, o.seed, &fb);
  const TriangleBvh ta(a), tb(b);
  std::vector<int> matched;  // per sample of b, the face of a holding its closest point
  const OneSided ab = one_sided(sa, a.V, tb), ba = one_sided(sb, b.V, ta, &matched);
  const double s = r.diag > 0 ? 1.0 / r.diag : 1.0;
  r.hausdorff_ab = ab.max * s, r.hausdorff_ba = ba.max * s;
  r.mean_ab = ab.mean * s, r.mean_ba = ba.mean * s;
  r.rms_ab = ab.rms * s, r.rms_ba = ba.rms * s;
  r.hausdorff = std::max(r.hausdorff_ab, r.hausdorff_ba);
  r.mean = std::max(r.mean_ab, r.mean_ba);
  r.rms = std::max(r.rms_ab, r.rms_ba);
  r.samples_a = ab.samples, r.samples_b = ba.samples;
  const std::vector<Vec3> nfa = face_normals(a), nfb = face_normals(b);
  std::vector<Vec3> nsa(sa.size()), nsb(sb.size());
  for (size_t i = 0; i < sa.size(); ++i) nsa[i] = nfa[fa[i]];
  for (size_t i = 0; i < sb.size(); ++i) nsb[i] = nfb[fb[i]];
  const PointErrors pe = point_errors(sa, nsa, sb, nsb);
  r.d1_mse = pe.d1(), r.d2_mse = pe.d2();
  r.peak = o.peak > 0 ? o.peak : r.diag;
  r.peak_mpeg = bbox_max_side(a);
  auto psnr = [](double peak, double mse) {
    return mse > 0 ? 10 * std::log10(3 * peak * peak / mse) : kInf;
  };
  r.d1_psnr = psnr(r.peak, r.d1_mse), r.d2_psnr = psnr(r.peak, r.d2_mse);
  r.d1_psnr_mpeg = psnr(r.peak_mpeg, r.d1_mse), r.d2_psnr_mpeg = psnr(r.peak_mpeg, r.d2_mse);
  // Normals of b's samples against a's at the matched points.
  const std::vector<Vec3> nva = vertex_normals(a);
  const PointCloudIndex va(a.V);
  auto accumulate = [](NormalDeviation* nd, const Vec3& u, const Vec3& v, double* sum,
                       int64_t* wrong) {
    if (norm2(u) == 0 || norm2(v) == 0) return;
    const double t = angle_deg(u, v);
    *sum += t, ++nd->samples;
    if (t > 90) ++*wrong;
  };
  double sum_face = 0, sum_vertex = 0;
  int64_t wrong_face = 0, wrong_vertex = 0;
  for (size_t i = 0; i < sb.size(); ++i) {
    if (matched[i] >= 0) accumulate(&r.normals, nsb[i], nfa[matched[i]], &sum_face, &wrong_face);
    double q;
    const int v = va.nearest(sb[i], &q);
    if (v >= 0) accumulate(&r.normals_vertex, nsb[i], nva[v], &sum_vertex, &wrong_vertex);
  }
  for (auto [nd, sum, wrong] : {std::tuple{&r.normals, sum_face, wrong_face},
                                std::tuple{&r.normals_vertex, sum_vertex, wrong_vertex}}) {
    if (nd->samples > 0)
      nd->mean_deg = sum / nd->samples, nd->wrong_fraction = double(wrong) / nd->samples;
  }
  return r;
}

namespace {

// PCHIP (Fritsch–Carlson) slopes for strictly increasing x.
std::vector<double> pchip_slopes(const std::vector<double>& x, const std::vector<double>& y) {
  const size_t n = x.size();
  std::vector<double> h(n - 1), del(n - 1), d(n, 0.0);
  for (size_t i = 0; i + 1 < n; ++i) h[i] = x[i + 1] - x[i], del[i] = (y[i + 1] - y[i]) / h[i];
  if (n == 2) {
    d[0] = d[1] = del[0];
    return d;
  }
  for (size_t i = 1; i + 1 < n; ++i) {
    if (del[i - 1] * del[i] <= 0) continue;
    const double w1 = 2 * h[i] + h[i - 1], w2 = h[i] + 2 * h[i - 1];
    d[i] = (w1 + w2) / (w1 / del[i - 1] + w2 / del[i]);
  }
  auto end_slope = [](double h0, double h1, double d0, double d1) {
    double s = ((2 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if (s * d0 <= 0) return 0.0;
    if (d0 * d1 <= 0 && std::fabs(s) > std::fabs(3 * d0)) return 3 * d0;
    return s;
  };
  d[0] = end_slope(h[0], h[1], del[0], del[1]);
  d[n - 1] = end_slope(h[n - 2], h[n - 3], del[n - 2], del[n - 3]);
  return d;
}

// Exact integral of the Hermite interpolant over [lo, hi] (a sub-interval of [x0, x_{n-1}]).
double pchip_integral(const std::vector<double>& x, const std::vector<double>& y, double lo,
                      double hi) {
  const std::vector<double> d = pchip_slopes(x, y);
  double total = 0;
  for (size_t i = 0; i + 1 < x.size(); ++i) {
    const double a = std::max(lo, x[i]), b = std::min(hi, x[i + 1]);
    if (!(b > a)) continue;
    const double h = x[i + 1] - x[i];
    // Antiderivative of the cubic Hermite basis in t = (s - x_i)/h, times h.
    auto F = [&](double s) {
      const double t = (s - x[i]) / h, t2 = t * t, t3 = t2 * t, t4 = t3 * t;
      const double h00 = t4 / 2 - t3 + t, h10 = t4 / 4 - 2 * t3 / 3 + t2 / 2;
      const double h01 = -t4 / 2 + t3, h11 = t4 / 4 - t3 / 3;
      return h * (h00 * y[i] + h10 * h * d[i] + h01 * y[i + 1] + h11 * h * d[i + 1]);
    };
    total += F(b) - F(a);
  }
  return total;
}

}  // namespace

double bd_rate(std::vector<std::pair<double, double>> anchor,
               std::vector<std::pair<double, double>> test) {
  auto prepare = [](std::vector<std::pair<double, double>>& c, std::vector<double>* q,
                    std::vector<double>* lr) {
    std::sort(c.begin(), c.end(), [](auto& l, auto& r) { return l.second < r.second; });
    for (const auto& [rate, quality] : c) {
      if (!(rate > 0) || !std::isfinite(quality)) continue;
      if (!q->empty() && quality <= q->back()) continue;  // keep x strictly increasing
      q->push_back(quality), lr->push_back(std::log(rate));
    }
    return q->size() >= 2;
  };
  std::vector<double> qa, ra, qt, rt;
  if (!prepare(anchor, &qa, &ra) || !prepare(test, &qt, &rt))
    return std::numeric_limits<double>::quiet_NaN();
  const double lo = std::max(qa.front(), qt.front()), hi = std::min(qa.back(), qt.back());
  if (!(hi > lo)) return std::numeric_limits<double>::quiet_NaN();
  const double ia = pchip_integral(qa, ra, lo, hi), it = pchip_integral(qt, rt, lo, hi);
  return (std::exp((it - ia) / (hi - lo)) - 1) * 100;
}

}  // namespace giv::metrics
