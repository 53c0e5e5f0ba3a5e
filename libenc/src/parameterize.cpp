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
#include <numeric>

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

using Block = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMat = Eigen::SparseMatrix<double, Eigen::RowMajor>;

// S^-1 applied with an LDLT factor, laid out for the solves (run ~15x per factorization): the
// forward substitution gathers along rows of L (CSR copy, made once per factorization) instead of
// scattering along columns, and both permutations are folded into the passes. Every entry sees
// the same operations in the same order as Eigen's column-oriented solve (bit-identical results);
// the solves are memory bound, so one pass over L per substitution serves all columns.
struct Precond {
  const Ldlt* f = nullptr;
  std::vector<int> row_begin, row_col;  // strictly lower L by rows, columns ascending
  std::vector<double> row_val;
  std::vector<int> pinv;  // P^-1 indices (identity when empty): y = P b is y[r] = b[pinv[r]]
  void setup(const Ldlt& ldlt) {
    f = &ldlt;
    const SpMat& l = ldlt.matrixL().nestedExpression();
    const int n = int(l.cols());
    const int* outer = l.outerIndexPtr();
    const int* inner = l.innerIndexPtr();
    const double* val = l.valuePtr();
    const int* nnz = l.innerNonZeroPtr();
    row_begin.assign(n + 1, 0);
    for (int j = 0; j < n; ++j) {
      const int end = nnz ? outer[j] + nnz[j] : outer[j + 1];
      for (int p = outer[j]; p < end; ++p)
        if (inner[p] > j) ++row_begin[inner[p] + 1];
    }
    std::partial_sum(row_begin.begin(), row_begin.end(), row_begin.begin());
    row_col.resize(size_t(row_begin[n]));
    row_val.resize(size_t(row_begin[n]));
    std::vector<int> fill(row_begin.begin(), row_begin.end() - 1);
    for (int j = 0; j < n; ++j) {  // columns in ascending order: each row's entries stay sorted
      const int end = nnz ? outer[j] + nnz[j] : outer[j + 1];
      for (int p = outer[j]; p < end; ++p) {
        if (inner[p] <= j) continue;
        const int q = fill[inner[p]]++;
        row_col[size_t(q)] = j;
        row_val[size_t(q)] = val[p];
      }
    }
    const auto& qi = ldlt.permutationPinv().indices();
    pinv.assign(qi.data(), qi.data() + qi.size());
  }
};

// x = S^-1 b for all columns at once. K > 0 fixes the column count at compile time (one tier: u
// and v), K = 0 takes it from b. `y` is workspace.
template <int K>
void ldlt_solve_block_k(const Precond& m, const Block& b, Block* x, Block* work) {
  const SpMat& l = m.f->matrixL().nestedExpression();
  const Eigen::VectorXd& d = m.f->vectorD();
  const int n = int(b.rows()), k = K > 0 ? K : int(b.cols());
  work->resize(n, k);
  x->resize(n, k);
  double* yd = work->data();  // row-major: the k values of one row are contiguous
  const double* bd = b.data();
  const bool permuted = !m.pinv.empty();
  // Forward: y = L^-1 P b, row r gathering its columns in ascending order.
  const int* rb = m.row_begin.data();
  const int* rc = m.row_col.data();
  const double* rv = m.row_val.data();
  for (int r = 0; r < n; ++r) {
    const double* br = bd + size_t(permuted ? m.pinv[size_t(r)] : r) * k;
    double acc[K > 0 ? K : 1];
    double* yr = yd + size_t(r) * k;
    double* t = K > 0 ? acc : yr;
    for (int c = 0; c < k; ++c) t[c] = br[c];
    for (int p = rb[r]; p < rb[r + 1]; ++p) {
      const double* yj = yd + size_t(rc[p]) * k;
      for (int c = 0; c < k; ++c) t[c] -= rv[p] * yj[c];
    }
    if (K > 0)
      for (int c = 0; c < k; ++c) yr[c] = t[c];
  }
  // Diagonal and backward: y_j = y_j / d_j - sum_r L_rj y_r (r ascending), written to x = P^-1 y.
  const int* outer = l.outerIndexPtr();
  const int* inner = l.innerIndexPtr();
  const double* val = l.valuePtr();
  const int* nnz = l.innerNonZeroPtr();
  double* xd = x->data();
  for (int j = n - 1; j >= 0; --j) {
    double acc[K > 0 ? K : 1];
    double* yj = yd + size_t(j) * k;
    double* t = K > 0 ? acc : yj;
    for (int c = 0; c < k; ++c) t[c] = yj[c] / d[j];
    const int end = nnz ? outer[j] + nnz[j] : outer[j + 1];
    for (int p = outer[j]; p < end; ++p) {
      if (inner[p] <= j) continue;
      const double* yr = yd + size_t(inner[p]) * k;
      for (int c = 0; c < k; ++c) t[c] -= val[p] * yr[c];
    }
    for (int c = 0; c < k; ++c) yj[c] = t[c];
    double* xj = xd + size_t(permuted ? m.pinv[size_t(j)] : j) * k;
    for (int c = 0; c < k; ++c) xj[c] = t[c];
  }
}

void ldlt_solve_block(const Precond& m, const Block& b, Block* x, Block* work) {
  if (b.cols() == 2)
    ldlt_solve_block_k<2>(m, b, x, work);
  else
    ldlt_solve_block_k<0>(m, b, x, work);
}

// out = A * in for a row-major sparse A and row-major blocks.
template <int K>
void spmv_block_k(const RowMat& a, const Block& in, Block* out) {
  const int n = int(a.rows()), k = K > 0 ? K : int(in.cols());
  out->resize(n, k);
  const int* outer = a.outerIndexPtr();
  const int* inner = a.innerIndexPtr();
  const double* val = a.valuePtr();
  const double* x = in.data();
  double* y = out->data();
  for (int i = 0; i < n; ++i) {
    double acc[K > 0 ? K : 1];
    double* yi = y + size_t(i) * k;
    double* t = K > 0 ? acc : yi;
    for (int c = 0; c < k; ++c) t[c] = 0;
    for (int p = outer[i]; p < outer[i + 1]; ++p) {
      const double* xj = x + size_t(inner[p]) * k;
      for (int c = 0; c < k; ++c) t[c] += val[p] * xj[c];
    }
    if (K > 0)
      for (int c = 0; c < k; ++c) yi[c] = t[c];
  }
}

void spmv_block(const RowMat& a, const Block& in, Block* out) {
  if (in.cols() == 2)
    spmv_block_k<2>(a, in, out);
  else
    spmv_block_k<0>(a, in, out);
}

// Right-preconditioned BiCGSTAB on all columns in lockstep (one fused preconditioner application
// per step for every column). x holds the initial guess. Returns the number of steps.
int bicgstab_block(const RowMat& a, const Precond& m, const Block& b, double tol, Block* x) {
  const int k = int(b.cols());
  Eigen::ArrayXd bnorm(k), rho = Eigen::ArrayXd::Ones(k), alpha = rho, omega = rho;
  for (int c = 0; c < k; ++c) bnorm[c] = std::max(b.col(c).norm(), 1e-300);
  Block r;
  spmv_block(a, *x, &r);
  r = b - r;
  const Block r0 = r;
  Block p = Block::Zero(b.rows(), k), v = p, y, s, z, t, work;
  std::vector<char> active(k);
  int left = 0;
  for (int c = 0; c < k; ++c) left += active[c] = r.col(c).norm() > tol * bnorm[c];
  const int max_it = 1000;
  int it = 0;
  while (left > 0 && it < max_it) {
    ++it;
    for (int c = 0; c < k; ++c) {
      if (!active[c]) {
        p.col(c).setZero();
        continue;
      }
      const double rho1 = r0.col(c).dot(r.col(c));
      const double beta = (rho1 / rho[c]) * (alpha[c] / omega[c]);
      p.col(c) = r.col(c) + beta * (p.col(c) - omega[c] * v.col(c));
      rho[c] = rho1;
    }
    ldlt_solve_block(m, p, &y, &work);
    spmv_block(a, y, &v);
    for (int c = 0; c < k; ++c) {
      if (!active[c]) {
        s.resize(b.rows(), k);
        s.col(c).setZero();
        continue;
      }
      alpha[c] = rho[c] / r0.col(c).dot(v.col(c));
      s.resize(b.rows(), k);
      s.col(c) = r.col(c) - alpha[c] * v.col(c);
      if (s.col(c).norm() <= tol * bnorm[c]) {
        x->col(c) += alpha[c] * y.col(c);
        active[c] = 0, --left;
        s.col(c).setZero();
      }
    }
    if (left == 0) break;
    ldlt_solve_block(m, s, &z, &work);
    spmv_block(a, z, &t);
    for (int c = 0; c < k; ++c) {
      if (!active[c]) continue;
      omega[c] = t.col(c).dot(s.col(c)) / std::max(t.col(c).squaredNorm(), 1e-300);
      x->col(c) += alpha[c] * y.col(c) + omega[c] * z.col(c);
      r.col(c) = s.col(c) - omega[c] * t.col(c);
      if (r.col(c).norm() <= tol * bnorm[c] || !std::isfinite(omega[c]) || omega[c] == 0)
        active[c] = 0, --left;
    }
  }
  return it;
}

// Right-preconditioned restarted GMRES on all columns in lockstep: one fused preconditioner
// application per Arnoldi step for every column (BiCGSTAB needs two). The preconditioned vectors
// are kept (flexible form) so no extra solve is needed to form the update. Returns the number of
// fused applications.
// GMRES storage kept between solves on a thread (Krylov bases of ~80 vectors of n doubles): freed
// and reallocated every solve, its pages went back to the kernel and faulted in again (~8% of the
// charting CPU was page faults).
struct GmresWork {
  static constexpr int kRestart = 40;
  struct Column {
    std::vector<Eigen::VectorXd> v, z;
    Eigen::VectorXd w;
    Eigen::MatrixXd h;
    Eigen::VectorXd g, cs, sn;
    int used = 0;
    bool run = false;
  };
  std::vector<Column> col;
  Block r, vin, zb, wb, work;
};

int gmres_block(const RowMat& a, const Precond& m, const Block& b, double tol, Block* x,
                GmresWork* ws) {
  const int n = int(b.rows()), k = int(b.cols());
  constexpr int kRestart = GmresWork::kRestart, kMaxApplications = 400;
  std::vector<double> bnorm(k);
  for (int c = 0; c < k; ++c) bnorm[c] = std::max(b.col(c).norm(), 1e-300);
  Block& r = ws->r;
  spmv_block(a, *x, &r);
  r = b - r;
  std::vector<char> active(k);
  for (int c = 0; c < k; ++c) active[c] = r.col(c).norm() > tol * bnorm[c];
  int apps = 0;
  auto& col = ws->col;
  if (int(col.size()) < k) col.resize(size_t(k));
  for (int c = 0; c < k; ++c) {
    col[size_t(c)].v.resize(kRestart + 1);
    col[size_t(c)].z.resize(kRestart);
  }
  Block &vin = ws->vin, &zb = ws->zb, &wb = ws->wb, &work = ws->work;
  vin.resize(n, k);
  while (apps < kMaxApplications && std::count(active.begin(), active.end(), 1) > 0) {
    for (int c = 0; c < k; ++c) {
      GmresWork::Column& q = col[c];
      q.used = 0, q.run = active[c];
      if (!q.run) continue;
      const double beta = r.col(c).norm();
      q.v[0] = r.col(c) / beta;
      q.h = Eigen::MatrixXd::Zero(kRestart + 1, kRestart);
      q.g = Eigen::VectorXd::Zero(kRestart + 1);
      q.g[0] = beta;
      q.cs = q.sn = Eigen::VectorXd::Zero(kRestart);
    }
    for (int j = 0; j < kRestart; ++j) {
      bool any = false;
      for (int c = 0; c < k; ++c) {
        if (col[c].run)
          vin.col(c) = col[c].v[j], any = true;
        else
          vin.col(c).setZero();
      }
      if (!any) break;
      ldlt_solve_block(m, vin, &zb, &work);
      spmv_block(a, zb, &wb);
      ++apps;
      for (int c = 0; c < k; ++c) {
        GmresWork::Column& q = col[c];
        if (!q.run) continue;
        q.z[j] = zb.col(c);
        Eigen::VectorXd& w = q.w;
        w = wb.col(c);
        for (int i = 0; i <= j; ++i) {  // modified Gram-Schmidt
          q.h(i, j) = w.dot(q.v[i]);
          w -= q.h(i, j) * q.v[i];
        }
        const double hn = w.norm();
        q.h(j + 1, j) = hn;
        for (int i = 0; i < j; ++i) {
          const double t = q.cs[i] * q.h(i, j) + q.sn[i] * q.h(i + 1, j);
          q.h(i + 1, j) = -q.sn[i] * q.h(i, j) + q.cs[i] * q.h(i + 1, j);
          q.h(i, j) = t;
        }
        const double den = std::hypot(q.h(j, j), q.h(j + 1, j));
        q.cs[j] = den > 0 ? q.h(j, j) / den : 1;
        q.sn[j] = den > 0 ? q.h(j + 1, j) / den : 0;
        q.h(j, j) = den;
        q.h(j + 1, j) = 0;
        q.g[j + 1] = -q.sn[j] * q.g[j];
        q.g[j] = q.cs[j] * q.g[j];
        q.used = j + 1;
        if (std::abs(q.g[j + 1]) <= tol * bnorm[c] || hn <= 1e-300)
          q.run = false;
        else
          q.v[j + 1] = w / hn;
      }
    }
    for (int c = 0; c < k; ++c) {
      GmresWork::Column& q = col[c];
      if (q.used == 0) continue;
      const Eigen::VectorXd y =
          q.h.topLeftCorner(q.used, q.used).triangularView<Eigen::Upper>().solve(q.g.head(q.used));
      for (int i = 0; i < q.used; ++i) x->col(c) += y[i] * q.z[i];
    }
    spmv_block(a, *x, &r);
    r = b - r;
    for (int c = 0; c < k; ++c) active[c] = active[c] && r.col(c).norm() > tol * bnorm[c];
  }
  return apps;
}

// Summed directed weights W_ij per vertex i, neighbours sorted by id (CSR). The pattern is built
// once; every reweighting iteration only refills the weights through the corner -> entry map.
struct Neighbours {
  std::vector<int> begin, vertex;
  std::vector<int> slot;  // CSR entry of corner weight w[f][k], at 6 f + k
  std::vector<int> mate;  // entry of (j, i) for entry (i, j), -1 if absent
  std::vector<double> weight;
  double transposed(int q) const { return mate[q] >= 0 ? weight[mate[q]] : 0.0; }
  void refill(const CornerWeights& w) {
    weight.assign(vertex.size(), 0.0);
    for (size_t f = 0; f < w.size(); ++f)
      for (int k = 0; k < 6; ++k) weight[slot[6 * f + k]] += w[f][k];
  }
};

Neighbours neighbours(const CutMesh& m) {
  const int nv = int(m.V.size());
  std::vector<int> raw_begin(nv + 1, 0);
  for (const auto& f : m.F)
    for (int v : f) raw_begin[v + 1] += 2;
  std::partial_sum(raw_begin.begin(), raw_begin.end(), raw_begin.begin());
  std::vector<std::pair<int, int>> raw(raw_begin[nv]);  // (neighbour, corner weight index)
  std::vector<int> fill(raw_begin.begin(), raw_begin.end() - 1);
  for (size_t f = 0; f < m.F.size(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int i = m.F[f][c];
      raw[fill[i]++] = {m.F[f][(c + 1) % 3], int(6 * f + 2 * c)};
      raw[fill[i]++] = {m.F[f][(c + 2) % 3], int(6 * f + 2 * c + 1)};
    }
  Neighbours nb;
  nb.begin.assign(nv + 1, 0);
  nb.slot.assign(6 * m.F.size(), 0);
  nb.vertex.reserve(raw.size() / 2 + nv);
  for (int i = 0; i < nv; ++i) {
    auto first = raw.begin() + raw_begin[i], last = raw.begin() + raw_begin[i + 1];
    std::sort(first, last);
    for (auto it = first; it != last; ++it) {
      if (!(int(nb.vertex.size()) > nb.begin[i] && nb.vertex.back() == it->first))
        nb.vertex.push_back(it->first);
      nb.slot[it->second] = int(nb.vertex.size()) - 1;
    }
    nb.begin[i + 1] = int(nb.vertex.size());
  }
  nb.mate.assign(nb.vertex.size(), -1);
  for (int i = 0; i < nv; ++i)
    for (int q = nb.begin[i]; q < nb.begin[i + 1]; ++q) {
      const int j = nb.vertex[q];
      const auto first = nb.vertex.begin() + nb.begin[j],
                 last = nb.vertex.begin() + nb.begin[j + 1];
      const auto it = std::lower_bound(first, last, i);
      if (it != last && *it == i) nb.mate[q] = int(it - nb.vertex.begin());
    }
  return nb;
}

// Fills a compressed sparse matrix from CSR arrays (rows of RowMajor, columns of ColMajor).
template <typename Mat>
void fill_compressed(int n, const std::vector<int>& outer, const std::vector<int>& inner,
                     const std::vector<double>& value, Mat* m) {
  *m = Mat(n, n);
  m->resizeNonZeros(Eigen::Index(inner.size()));
  std::copy(outer.begin(), outer.end(), m->outerIndexPtr());
  std::copy(inner.begin(), inner.end(), m->innerIndexPtr());
  std::copy(value.begin(), value.end(), m->valuePtr());
}

}  // namespace

int choose_iterate(const std::vector<double>& stretch) {
  if (stretch.empty()) return -1;
  auto value = [&](size_t k) {
    return std::isfinite(stretch[k]) ? stretch[k] : std::numeric_limits<double>::infinity();
  };
  double least = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < stretch.size(); ++k) least = std::min(least, value(k));
  for (size_t k = stretch.size(); k-- > 0;)
    if (value(k) <= kStretchBlowup * least) return int(k);
  return int(stretch.size()) - 1;  // every stretch infinite
}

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
    solver = tutte ? ParamOptions::Solver::kLDLT : ParamOptions::Solver::kGMRESLDLT;

  CornerWeights w = base_weights(mesh, options.weights);
  // choose_iterate's pick among the iterates so far. A new iterate within kStretchBlowup of the
  // least stretch (always so when it is the new least) becomes the pick; any other leaves the
  // least, hence the pick, unchanged. So one earlier map is kept, never the last (still in *uv).
  struct Pick {
    int iter = -1, flips = 0, zeros = 0;
    std::vector<std::vector<Eigen::Vector2d>> uv;
  } pick;
  std::vector<double> stretches;
  double least = std::numeric_limits<double>::infinity();
  // The sparsity pattern is the same in every reweighting iteration: order and analyze it once.
  Ldlt ldlt;
  thread_local Precond pre;  // kept on the thread, as GmresWork
  thread_local Block work;
  thread_local GmresWork gmres_work;
  bool analyzed = false;
  auto factor = [&](const SpMat& m) {
    if (!analyzed) ldlt.analyzePattern(m), analyzed = true;
    ldlt.factorize(m);
    if (ldlt.info() != Eigen::Success) return false;
    pre.setup(ldlt);
    return true;
  };
  Neighbours nb = neighbours(mesh);
  for (int iter = 0; iter <= options.stretch_iterations; ++iter) {
    // Rows of free vertices: sum_j W_ij (u_i - u_j) = 0, fixed neighbours to the right-hand side.
    // The symmetrized matrix S (weights (W_ij + W_ji)/2) has the same pattern; it is the system
    // itself for Tutte and the preconditioner for mean value weights.
    nb.refill(w);
    Block rhs = Block::Zero(n, 2 * tiers);
    std::vector<int> outer(n + 1, 0), inner;
    std::vector<double> aval, sval;
    inner.reserve(nb.vertex.size() + n);
    aval.reserve(nb.vertex.size() + n);
    sval.reserve(nb.vertex.size() + n);
    for (int i = 0; i < nv; ++i) {
      const int ri = row[i];
      if (ri < 0) continue;
      double adiag = 0, sdiag = 0;
      size_t diag_at = 0;
      bool diag_done = false;
      for (int q = nb.begin[i]; q < nb.begin[i + 1]; ++q) {
        const int j = nb.vertex[q], rj = row[j];
        const double wij = nb.weight[q], sij = 0.5 * (wij + nb.transposed(q));
        adiag += wij;
        sdiag += sij;
        if (rj < 0) {
          for (int t = 0; t < tiers; ++t) {
            rhs(ri, 2 * t) += wij * (*uv)[t][j].x();
            rhs(ri, 2 * t + 1) += wij * (*uv)[t][j].y();
          }
          continue;
        }
        // Rows are numbered in vertex order, so columns stay sorted; the diagonal goes in place.
        if (!diag_done && rj > ri) {
          diag_at = inner.size();
          inner.push_back(ri), aval.push_back(0), sval.push_back(0);
          diag_done = true;
        }
        inner.push_back(rj), aval.push_back(-wij), sval.push_back(-sij);
      }
      if (!diag_done) {
        diag_at = inner.size();
        inner.push_back(ri), aval.push_back(0), sval.push_back(0);
      }
      aval[diag_at] = adiag;
      sval[diag_at] = sdiag;
      outer[ri + 1] = int(inner.size());
    }
    Block x(n, 2 * tiers);
    const double tol = std::max(options.tolerance, iter < options.stretch_iterations
                                                       ? options.intermediate_tolerance
                                                   : iter > 0 ? options.reweighted_tolerance
                                                              : 0.0);
    RowMat a;
    if (n > 0) {
      fill_compressed(n, outer, inner, aval, &a);
      switch (solver) {
        case ParamOptions::Solver::kLDLT: {
          SpMat sm;
          fill_compressed(n, outer, inner, sval, &sm);  // == A for Tutte weights
          if (!factor(sm))
            return Status(StatusCode::kInternal, "parameterize: LDLT factorization failed");
          ldlt_solve_block(pre, rhs, &x, &work);
          break;
        }
        case ParamOptions::Solver::kSparseLU: {
          const SpMat ac = a;
          Eigen::SparseLU<SpMat, Eigen::COLAMDOrdering<int>> lu;
          lu.analyzePattern(ac);
          lu.factorize(ac);
          if (lu.info() != Eigen::Success)
            return Status(StatusCode::kInternal, "parameterize: LU factorization failed");
          const Eigen::MatrixXd xs = lu.solve(Eigen::MatrixXd(rhs));
          x = xs;
          break;
        }
        case ParamOptions::Solver::kBiCGSTABILUT: {
          const SpMat ac = a;
          Eigen::BiCGSTAB<SpMat, Eigen::IncompleteLUT<double>> bi;
          bi.setTolerance(tol);
          bi.compute(ac);
          if (bi.info() != Eigen::Success)
            return Status(StatusCode::kInternal, "parameterize: ILUT failed");
          for (int c = 0; c < 2 * tiers; ++c) {
            x.col(c) = bi.solve(Eigen::VectorXd(rhs.col(c)));
            stats->iterations += int(bi.iterations());
          }
          break;
        }
        default: {
          SpMat sm;
          fill_compressed(n, outer, inner, sval, &sm);
          if (!factor(sm))
            return Status(StatusCode::kInternal,
                          "parameterize: preconditioner factorization failed");
          ldlt_solve_block(pre, rhs, &x, &work);
          stats->iterations += solver == ParamOptions::Solver::kGMRESLDLT
                                   ? gmres_block(a, pre, rhs, tol, &x, &gmres_work)
                                   : bicgstab_block(a, pre, rhs, tol, &x);
        }
      }
      if (!x.allFinite()) return Status(StatusCode::kInternal, "parameterize: solve diverged");
    }
    ++stats->solves;
    int flips = 0, zeros = 0;
    auto take = [&] {
      for (int v = 0; v < nv; ++v)
        if (row[v] >= 0)
          for (int t = 0; t < tiers; ++t)
            (*uv)[t][v] = Eigen::Vector2d(x(row[v], 2 * t), x(row[v], 2 * t + 1));
      flips = zeros = 0;
      for (int t = 0; t < tiers; ++t) {
        int fl = 0, z = 0;
        count_flips(mesh, (*uv)[t], &fl, &z);
        flips += fl, zeros += z;
      }
    };
    take();
    // Positive weights and a convex boundary give an embedding: flips are the iterative solve's
    // residual (horse-gallop, reweighted, 1e-8: 10 frames with 3-10 flipped triangles). Polish
    // such a map from where it stands.
    const bool iterative =
        solver == ParamOptions::Solver::kGMRESLDLT || solver == ParamOptions::Solver::kBiCGSTABLDLT;
    if (flips > 0 && n > 0 && iterative && options.polish_tolerance > 0 &&
        options.polish_tolerance < tol) {
      stats->iterations += solver == ParamOptions::Solver::kGMRESLDLT
                               ? gmres_block(a, pre, rhs, options.polish_tolerance, &x, &gmres_work)
                               : bicgstab_block(a, pre, rhs, options.polish_tolerance, &x);
      if (!x.allFinite()) return Status(StatusCode::kInternal, "parameterize: solve diverged");
      ++stats->polished;
      take();
    }
    double stretch = l2_stretch(mesh, (*uv)[0]);
    if (!std::isfinite(stretch)) stretch = std::numeric_limits<double>::infinity();
    stretches.push_back(stretch);
    least = std::min(least, stretch);
    const bool last = iter == options.stretch_iterations;
    if (stretch <= kStretchBlowup * least) {
      pick.iter = iter, pick.flips = flips, pick.zeros = zeros;
      if (!last) pick.uv = *uv;
    }
    if (last) break;
    // Reweighted Tutte weights are no longer symmetric.
    if (solver == ParamOptions::Solver::kLDLT) solver = ParamOptions::Solver::kGMRESLDLT;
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
  if (pick.iter != choose_iterate(stretches))
    return Status(StatusCode::kInternal, "parameterize: chosen iterate not kept");
  if (pick.iter + 1 != int(stretches.size())) *uv = std::move(pick.uv);
  stats->flipped = pick.flips;
  stats->zero_area = pick.zeros;
  stats->stretch_l2 = stretches[pick.iter];
  return Status::ok();
}

}  // namespace giv::enc
