// Minimum-cost assignment (Kuhn-Munkres with potentials, O(n^2 m)), used to match features
// between frames. Costs must be finite.
#ifndef GIV_ENC_HUNGARIAN_HPP
#define GIV_ENC_HUNGARIAN_HPP

#include <vector>

namespace giv::enc {

// cost is rows x cols, row-major. Every row (if rows <= cols) or every column (otherwise) is
// assigned; row_to_col[i] = -1 for the rows left out. Returns the total cost.
double hungarian(const std::vector<double>& cost, int rows, int cols, std::vector<int>* row_to_col);

// Assignment where any row or column may stay unmatched at `unmatched_cost` each (dummy rows and
// columns), so a pair is matched only if its cost is below 2 * unmatched_cost and it helps
// globally. row_to_col[i] = -1 for unmatched rows. Returns the total cost including dummies.
double match_with_dummies(const std::vector<double>& cost, int rows, int cols,
                          double unmatched_cost, std::vector<int>* row_to_col);

// Same with a separate dummy cost per row and per column (e.g. a weak candidate that may go
// unmatched for free).
double match_with_dummies(const std::vector<double>& cost, int rows, int cols,
                          const std::vector<double>& row_unmatched,
                          const std::vector<double>& col_unmatched, std::vector<int>* row_to_col);

}  // namespace giv::enc

#endif  // GIV_ENC_HUNGARIAN_HPP
