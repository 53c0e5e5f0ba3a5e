// AABB tree with branch-and-bound nearest-face queries.
#include "distance.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace giv::cli {

using Vec = Eigen::Vector3d;

namespace {

// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5), squared.
double point_triangle_sq(const Vec& p, const Vec& a, const Vec& b, const Vec& c) {
  const Vec ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.squaredNorm();
  const Vec bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.squaredNorm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return (ap - v * ab).squaredNorm();
  }
  const Vec cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.squaredNorm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return (ap - w * ac).squaredNorm();
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return (bp - w * (c - b)).squaredNorm();
  }
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0)) {  // degenerate triangle: nearest of its vertices
    return std::min({ap.squaredNorm(), bp.squaredNorm(), cp.squaredNorm()});
  }
  const double v = vb / denom, w = vc / denom;
  return (ap - ab * v - ac * w).squaredNorm();
}

double box_sq(const Vec& p, const Vec& lo, const Vec& hi) {
  const Vec d = (lo - p).cwiseMax(p - hi).cwiseMax(Vec::Zero());
  return d.squaredNorm();
}

}  // namespace

SurfaceDistance::SurfaceDistance(const enc::TriMesh& mesh) : mesh_(mesh) {
  faces_.resize(mesh.F.size());
  for (size_t i = 0; i < faces_.size(); ++i) faces_[i] = int(i);
  nodes_.reserve(2 * faces_.size() / 3 + 2);
  if (!faces_.empty()) build(0, int(faces_.size()));
}

int SurfaceDistance::build(int begin, int end) {
  const int id = int(nodes_.size());
  nodes_.emplace_back();
  Vec lo = Vec::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  Vec clo = lo, chi = hi;
  for (int i = begin; i < end; ++i) {
    const auto& f = mesh_.F[faces_[i]];
    Vec centroid = Vec::Zero();
    for (int k = 0; k < 3; ++k) {
      lo = lo.cwiseMin(mesh_.V[f[k]]);
      hi = hi.cwiseMax(mesh_.V[f[k]]);
      centroid += mesh_.V[f[k]];
    }
    centroid /= 3.0;
    clo = clo.cwiseMin(centroid);
    chi = chi.cwiseMax(centroid);
  }
  nodes_[id].lo = lo;
  nodes_[id].hi = hi;
  if (end - begin <= 4) {
    nodes_[id].begin = begin;
    nodes_[id].end = end;
    return id;
  }
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const int mid = (begin + end) / 2;
  auto key = [&](int f) {
    const auto& t = mesh_.F[f];
    return mesh_.V[t[0]][axis] + mesh_.V[t[1]][axis] + mesh_.V[t[2]][axis];
  };
  std::nth_element(faces_.begin() + begin, faces_.begin() + mid, faces_.begin() + end,
                   [&](int a, int b) { return key(a) < key(b); });
  const int left = build(begin, mid);
  const int right = build(mid, end);
  nodes_[id].left = left;
  nodes_[id].right = right;
  return id;
}

double SurfaceDistance::operator()(const Vec& p) const {
  double best = std::numeric_limits<double>::infinity();
  if (nodes_.empty()) return best;
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    if (box_sq(p, n.lo, n.hi) >= best) continue;
    if (n.left < 0) {
      for (int i = n.begin; i < n.end; ++i) {
        const auto& f = mesh_.F[faces_[i]];
        best = std::min(best, point_triangle_sq(p, mesh_.V[f[0]], mesh_.V[f[1]], mesh_.V[f[2]]));
      }
      continue;
    }
    // Visit the nearer child first (pushed last).
    const double dl = box_sq(p, nodes_[n.left].lo, nodes_[n.left].hi);
    const double dr = box_sq(p, nodes_[n.right].lo, nodes_[n.right].hi);
    if (top + 2 > 128) continue;  // cannot happen: median splits keep the depth ~log2(F)
    if (dl < dr) {
      stack[top++] = n.right;
      stack[top++] = n.left;
    } else {
      stack[top++] = n.left;
      stack[top++] = n.right;
    }
  }
  return std::sqrt(best);
}

double MeshDistance::rms() const {
  return samples > 0 ? std::sqrt(sum_sq / samples) : 0.0;
}

MeshDistance symmetric_distance(const enc::TriMesh& a, const enc::TriMesh& b) {
  MeshDistance out;
  const SurfaceDistance to_a(a), to_b(b);
  for (const Vec& v : a.V) {
    const double d = to_b(v);
    out.sum_sq += d * d, ++out.samples, out.max = std::max(out.max, d);
  }
  for (const Vec& v : b.V) {
    const double d = to_a(v);
    out.sum_sq += d * d, ++out.samples, out.max = std::max(out.max, d);
  }
  return out;
}

double bbox_diagonal(const enc::TriMesh& m) {
  if (m.V.empty()) return 0;
  Vec lo = m.V[0], hi = m.V[0];
  for (const Vec& v : m.V) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  return (hi - lo).norm();
}

}  // namespace giv::cli
