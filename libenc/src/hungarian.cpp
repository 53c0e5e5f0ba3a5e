#include "hungarian.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace giv::enc {
namespace {

// rows <= cols. a is 1-based internally as in the classical potentials formulation.
double solve(const std::vector<double>& a, int n, int m, std::vector<int>* row_to_col) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0), v(m + 1, 0);
  std::vector<int> p(m + 1, 0), way(m + 1, 0);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(m + 1, inf);
    std::vector<char> used(m + 1, 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = a[(i0 - 1) * m + (j - 1)] - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      if (j1 == 0) break;  // cannot happen with finite costs; guards against NaN
      for (int j = 0; j <= m; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0);
  }
  row_to_col->assign(n, -1);
  double total = 0;
  for (int j = 1; j <= m; ++j) {
    if (p[j] > 0) {
      (*row_to_col)[p[j] - 1] = j - 1;
      total += a[(p[j] - 1) * m + (j - 1)];
    }
  }
  return total;
}

}  // namespace

double hungarian(const std::vector<double>& cost, int rows, int cols,
                 std::vector<int>* row_to_col) {
  row_to_col->assign(std::max(rows, 0), -1);
  if (rows <= 0 || cols <= 0 || static_cast<int>(cost.size()) < rows * cols) return 0;
  if (rows <= cols) return solve(cost, rows, cols, row_to_col);
  std::vector<double> t(static_cast<size_t>(rows) * cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) t[j * rows + i] = cost[i * cols + j];
  }
  std::vector<int> col_to_row;
  const double total = solve(t, cols, rows, &col_to_row);
  for (int j = 0; j < cols; ++j) {
    if (col_to_row[j] >= 0) (*row_to_col)[col_to_row[j]] = j;
  }
  return total;
}

double match_with_dummies(const std::vector<double>& cost, int rows, int cols,
                          double unmatched_cost, std::vector<int>* row_to_col) {
  return match_with_dummies(cost, rows, cols,
                            std::vector<double>(std::max(rows, 0), unmatched_cost),
                            std::vector<double>(std::max(cols, 0), unmatched_cost), row_to_col);
}

double match_with_dummies(const std::vector<double>& cost, int rows, int cols,
                          const std::vector<double>& row_unmatched,
                          const std::vector<double>& col_unmatched, std::vector<int>* row_to_col) {
  row_to_col->assign(std::max(rows, 0), -1);
  rows = std::max(rows, 0);
  cols = std::max(cols, 0);
  if (static_cast<int>(row_unmatched.size()) < rows ||
      static_cast<int>(col_unmatched.size()) < cols ||
      static_cast<int>(cost.size()) < rows * cols) {
    return 0;
  }
  double dummies = 0;
  if (rows == 0 || cols == 0) {
    for (int i = 0; i < rows; ++i) dummies += row_unmatched[i];
    for (int j = 0; j < cols; ++j) dummies += col_unmatched[j];
    return dummies;
  }
  // (rows + cols)^2: [real | row dummies] over [column dummies | zeros].
  const int n = rows + cols;
  double big = 0;
  for (int i = 0; i < rows * cols; ++i) big = std::max(big, std::abs(cost[i]));
  for (double c : row_unmatched) big = std::max(big, std::abs(c));
  for (double c : col_unmatched) big = std::max(big, std::abs(c));
  big = 4 * big * n + 1;
  std::vector<double> a(static_cast<size_t>(n) * n, 0.0);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      double c = 0;
      if (i < rows && j < cols) {
        c = cost[i * cols + j];
      } else if (i < rows) {
        c = (j - cols == i) ? row_unmatched[i] : big;
      } else if (j < cols) {
        c = (i - rows == j) ? col_unmatched[j] : big;
      }
      a[i * n + j] = c;
    }
  }
  std::vector<int> r2c;
  const double total = solve(a, n, n, &r2c);
  for (int i = 0; i < rows; ++i) {
    if (r2c[i] < cols) (*row_to_col)[i] = r2c[i];
  }
  return total;
}

}  // namespace giv::enc
