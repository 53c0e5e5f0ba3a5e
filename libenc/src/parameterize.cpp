#include "parameterize.hpp"

#include <Eigen/Geometry>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>

namespace giv::enc {
namespace {

using SpMat = Eigen::SparseMatrix<double>;
using Ldlt = Eigen::SimplicialLDLT<SpMat, Eigen::Lower, Eigen::AMDOrdering<int>>;

// Directed weights per face corner: w[f][2c] for F[f][c] -> F[f][c+1], w[f][2c+1] for -> F[f][c+2].
using CornerWeights = std::vector<std::array<double, 6>>;

CornerWeights base_weights(const CutMesh& m, ParamOptions::Weights kind) {
  CornerWeights w(m.F.size());
  for (size_t f = 0; f < m.F.size(); ++f) {
    for (int c = 0; c < 3; ++c) {
      if (kind == ParamOptions::Weights::kTutte) {
        w[f][2 * c] = w[f][2 * c + 1] = 0.5;  // two faces per interior edge: weight 1
        continue;
      }
      const Eigen::Vector3d& p = m.V[m.F[f][c]];
      const Eigen::Vector3d e1 = m.V[m.F[f][(c + 1) % 3]] - p, e2 = m.V[m.F[f][(c + 2) % 3]] - p;
      const double l1 = e1.norm(), l2 = e2.norm();
      // tan(angle/2) = |e1 x e2| / (|e1||e2| + e1.e2), no trigonometry, stable for small angles.
      const double den = l1 * l2 + e1.dot(e2);
      double t = den > 0 ? e1.cross(e2).norm() / den : 1e8;
      if (!(t > 0) || !std::isfinite(t)) t = 1e-8;
      constexpr double kTiny = 1e-300;
      w[f][2 * c] = t / std::max(l1, kTiny);
      w[f][2 * c + 1] = t / std::max(l2, kTiny);
    }
  }
  return w;
}

double face_stretch_sq(const Eigen::Vector3d& q1, const Eigen::Vector3d& q2,
                       const Eigen::Vector3d& q3, const Eigen::Vector2d& p1,
                       const Eigen::Vector2d& p2, const Eigen::Vector2d& p3, double* area2d) {
  const double a2 = (p2.x() - p1.x()) * (p3.y() - p1.y()) - (p3.x() - p1.x()) * (p2.y() - p1.y());
  *area2d = a2 / 2;
  if (!(a2 > 0)) return -1;
  const Eigen::Vector3d ss =
      (q1 * (p2.y() - p3.y()) + q2 * (p3.y() - p1.y()) + q3 * (p1.y() - p2.y())) / a2;
  const Eigen::Vector3d st =
      (q1 * (p3.x() - p2.x()) + q2 * (p1.x() - p3.x()) + q3 * (p2.x() - p1.x())) / a2;
  return (ss.squaredNorm() + st.squaredNorm()) / 2;
}

// Right-preconditioned BiCGSTAB, x holds the initial guess. Returns iterations used.
template <typename Precond>
int bicgstab(const SpMat& a, const Precond& m, const Eigen::VectorXd& b, double tol,
             Eigen::VectorXd* x) {
  const double bnorm = std::max(b.norm(), 1e-300);
  Eigen::VectorXd r = b - a * *x;
  if (r.norm() <= tol * bnorm) return 0;
  const Eigen::VectorXd r0 = r;
  Eigen::VectorXd p = Eigen::VectorXd::Zero(b.size()), v = p, y, s, z, t;
  double rho = 1, alpha = 1, omega = 1;
  const int max_it = 1000;
  for (int it = 1; it <= max_it; ++it) {
    const double rho1 = r0.dot(r);
    if (rho1 == 0) return it;
    p = r + (rho1 / rho) * (alpha / omega) * (p - omega * v);
    rho = rho1;
    y = m.solve(p);
    v = a * y;
    alpha = rho / r0.dot(v);
    s = r - alpha * v;
    if (s.norm() <= tol * bnorm) {
      *x += alpha * y;
      return it;
    }
    z = m.solve(s);
    t = a * z;
    omega = t.dot(s) / std::max(t.squaredNorm(), 1e-300);
    *x += alpha * y + omega * z;
    r = s - omega * t;
    if (r.norm() <= tol * bnorm) return it;
  }
  return max_it;
}

}  // namespace

void count_flips(const CutMesh& mesh, const std::vector<Eigen::Vector2d>& uv, int* flipped,
                 int* zero_area) {
  constexpr double kEps = 1e-12;
  *flipped = *zero_area = 0;
  for (const auto& f : mesh.F) {
    const Eigen::Vector2d a = uv[f[1]] - uv[f[0]], b = uv[f[2]] - uv[f[0]];
    const double a2 = a.x() * b.y() - a.y() * b.x();
    if (a2 < -kEps)
      ++*flipped;
    else if (a2 <= kEps)
      ++*zero_area;
  }
}

double l2_stretch(const CutMesh& mesh, const std::vector<Eigen::Vector2d>& uv) {
  double num = 0, area3d = 0, area2d = 0;
  for (const auto& f : mesh.F) {
    double a2d = 0;
    const double st = face_stretch_sq(mesh.V[f[0]], mesh.V[f[1]], mesh.V[f[2]], uv[f[0]], uv[f[1]],
                                      uv[f[2]], &a2d);
    const double a3d =
        0.5 * (mesh.V[f[1]] - mesh.V[f[0]]).cross(mesh.V[f[2]] - mesh.V[f[0]]).norm();
    if (st < 0) continue;
    num += st * a3d;
    area3d += a3d;
    area2d += a2d;
  }
  if (area3d <= 0) return std::numeric_limits<double>::infinity();
  return std::sqrt(num / area3d) * std::sqrt(area2d / area3d);
}

Status parameterize(const CutMesh& mesh,
                    const std::vector<std::vector<std::pair<int, Eigen::Vector2d>>>& boundary,
                    const ParamOptions& options, std::vector<std::vector<Eigen::Vector2d>>* uv,
                    ParamStats* stats) {
  *stats = ParamStats();
  const int nv = int(mesh.V.size());
  const int tiers = int(boundary.size());
  if (tiers == 0 || boundary[0].empty())
    return Status(StatusCode::kInvalidArgument, "parameterize: no boundary");
  std::vector<int> slot(nv, -1);  // fixed: index into boundary[t]
  for (size_t i = 0; i < boundary[0].size(); ++i) slot[boundary[0][i].first] = int(i);
  for (const auto& b : boundary) {
    if (b.size() != boundary[0].size())
      return Status(StatusCode::kInvalidArgument, "parameterize: tiers fix different vertices");
    for (size_t i = 0; i < b.size(); ++i)
      if (b[i].first != boundary[0][i].first)
        return Status(StatusCode::kInvalidArgument, "parameterize: tiers fix different vertices");
  }
  std::vector<char> referenced(nv, 0);
  for (const auto& f : mesh.F)
    for (int v : f) referenced[v] = 1;
  std::vector<int> row(nv, -1);
  int n = 0;
  for (int v = 0; v < nv; ++v)
    if (referenced[v] && slot[v] < 0) row[v] = n++;

  uv->assign(tiers, std::vector<Eigen::Vector2d>(nv, Eigen::Vector2d::Zero()));
  for (int t = 0; t < tiers; ++t)
    for (const auto& [v, p] : boundary[t]) (*uv)[t][v] = p;

  const bool tutte = options.weights == ParamOptions::Weights::kTutte;
  ParamOptions::Solver solver = options.solver;
  if (solver == ParamOptions::Solver::kAuto || (solver == ParamOptions::Solver::kLDLT && !tutte))
    solver = tutte ? ParamOptions::Solver::kLDLT : ParamOptions::Solver::kBiCGSTABLDLT;

  CornerWeights w = base_weights(mesh, options.weights);
  std::vector<std::vector<Eigen::Vector2d>> best;
  double best_stretch = std::numeric_limits<double>::infinity();
  int best_flips = std::numeric_limits<int>::max();
  std::vector<Eigen::Triplet<double>> trip, sym;
  for (int iter = 0; iter <= options.stretch_iterations; ++iter) {
    // Rows of free vertices: sum_j w_ij (u_i - u_j) = 0, fixed neighbours to the right-hand side.
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, 2 * tiers);
    trip.clear();
    sym.clear();
    trip.reserve(size_t(9) * mesh.F.size());
    for (size_t f = 0; f < mesh.F.size(); ++f) {
      for (int c = 0; c < 3; ++c) {
        const int i = mesh.F[f][c], ri = row[i];
        for (int k = 0; k < 2; ++k) {
          const int j = mesh.F[f][(c + 1 + k) % 3], rj = row[j];
          const double wij = w[f][2 * c + k];
          if (ri >= 0) {
            trip.emplace_back(ri, ri, wij);
            if (rj >= 0) {
              trip.emplace_back(ri, rj, -wij);
            } else {
              for (int t = 0; t < tiers; ++t) {
                rhs(ri, 2 * t) += wij * (*uv)[t][j].x();
                rhs(ri, 2 * t + 1) += wij * (*uv)[t][j].y();
              }
            }
          }
          if (solver == ParamOptions::Solver::kBiCGSTABLDLT) {
            const double s = 0.5 * wij;
            if (ri >= 0) sym.emplace_back(ri, ri, s);
            if (rj >= 0) sym.emplace_back(rj, rj, s);
            if (ri >= 0 && rj >= 0) sym.emplace_back(ri, rj, -s), sym.emplace_back(rj, ri, -s);
          }
        }
      }
    }
    Eigen::MatrixXd x(n, 2 * tiers);
    if (n > 0) {
      SpMat a(n, n);
      a.setFromTriplets(trip.begin(), trip.end());
      switch (solver) {
        case ParamOptions::Solver::kLDLT: {
          Ldlt ldlt(a);
          if (ldlt.info() != Eigen::Success)
            return Status(StatusCode::kInternal, "parameterize: LDLT factorization failed");
          x = ldlt.solve(rhs);
          break;
        }
        case ParamOptions::Solver::kSparseLU: {
          Eigen::SparseLU<SpMat, Eigen::COLAMDOrdering<int>> lu;
          lu.analyzePattern(a);
          lu.factorize(a);
          if (lu.info() != Eigen::Success)
            return Status(StatusCode::kInternal, "parameterize: LU factorization failed");
          x = lu.solve(rhs);
          break;
        }
        case ParamOptions::Solver::kBiCGSTABILUT: {
          Eigen::BiCGSTAB<SpMat, Eigen::IncompleteLUT<double>> bi;
          bi.setTolerance(options.tolerance);
          bi.compute(a);
          if (bi.info() != Eigen::Success)
            return Status(StatusCode::kInternal, "parameterize: ILUT failed");
          for (int c = 0; c < 2 * tiers; ++c) {
            x.col(c) = bi.solve(rhs.col(c));
            stats->iterations += int(bi.iterations());
          }
          break;
        }
        default: {
          SpMat s(n, n);
          s.setFromTriplets(sym.begin(), sym.end());
          Ldlt pre(s);
          if (pre.info() != Eigen::Success)
            return Status(StatusCode::kInternal,
                          "parameterize: preconditioner factorization failed");
          for (int c = 0; c < 2 * tiers; ++c) {
            Eigen::VectorXd xc = pre.solve(rhs.col(c));
            stats->iterations += bicgstab(a, pre, rhs.col(c), options.tolerance, &xc);
            x.col(c) = xc;
          }
        }
      }
      if (!x.allFinite()) return Status(StatusCode::kInternal, "parameterize: solve diverged");
    }
    ++stats->solves;
    for (int v = 0; v < nv; ++v)
      if (row[v] >= 0)
        for (int t = 0; t < tiers; ++t)
          (*uv)[t][v] = Eigen::Vector2d(x(row[v], 2 * t), x(row[v], 2 * t + 1));
    int flips = 0, zeros = 0;
    for (int t = 0; t < tiers; ++t) {
      int fl = 0, z = 0;
      count_flips(mesh, (*uv)[t], &fl, &z);
      flips += fl, zeros += z;
    }
    const double stretch = l2_stretch(mesh, (*uv)[0]);
    if (iter == 0 || flips < best_flips || (flips == best_flips && stretch < best_stretch)) {
      best = *uv;
      best_flips = flips;
      best_stretch = stretch;
      stats->flipped = flips;
      stats->zero_area = zeros;
      stats->stretch_l2 = stretch;
    }
    if (iter == options.stretch_iterations) break;
    // Reweighted Tutte weights are no longer symmetric.
    if (solver == ParamOptions::Solver::kLDLT) solver = ParamOptions::Solver::kBiCGSTABLDLT;
    // Reweight by the area-weighted vertex stretch of tier 0 (Yoshizawa et al. 2004).
    std::vector<double> num(nv, 0), den(nv, 0);
    for (const auto& f : mesh.F) {
      double a2d = 0;
      const auto& u0 = (*uv)[0];
      const double st = face_stretch_sq(mesh.V[f[0]], mesh.V[f[1]], mesh.V[f[2]], u0[f[0]],
                                        u0[f[1]], u0[f[2]], &a2d);
      if (st < 0) continue;
      const double a3d = (mesh.V[f[1]] - mesh.V[f[0]]).cross(mesh.V[f[2]] - mesh.V[f[0]]).norm();
      for (int v : f) num[v] += st * a3d, den[v] += a3d;
    }
    for (size_t f = 0; f < mesh.F.size(); ++f)
      for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 2; ++k) {
          const int j = mesh.F[f][(c + 1 + k) % 3];
          const double sigma = den[j] > 0 ? std::sqrt(num[j] / den[j]) : 0;
          if (sigma > 0 && std::isfinite(sigma)) w[f][2 * c + k] /= sigma;
        }
  }
  *uv = std::move(best);
  return Status::ok();
}

}  // namespace giv::enc
