#pragma once
// A declared sparse Jacobian against the function it differentiates (issue 36 item 6):
// the pattern's size, its validity, and a finite-difference probe that finds a
// non-zero the pattern misses (and, optionally, a value that is wrong).  AddModel runs
// it on a model's sparse df/dy and on its splits' sparse dfF/dy and dfS/dy at the
// initial state (simulation/registry.cc); CheckAdditiveSplitAt runs it with the values
// checked (core/additive_split.h).
//
// The probe costs 2 evaluations per group of structurally orthogonal columns (no two
// columns of a group share a row of the pattern: Curtis, Powell & Reid's grouping, by
// greedy colouring), 3 groups for a tridiagonal pattern, not 2 n evaluations: with
// h_j = 1e-6 max(1, |y_j|) and d = sum over a group of h_j e_j,
//   (f(y + d) - f(y - d)) / 2 = sum_j J(:, j) h_j + O(h^3),
// and in row i at most one column j of the group is structural, so row i gives
// J(i, j) h_j, or 0 when none is.  A row that disagrees is resolved column by column
// (2 evaluations per column of that group, once), so the message names the entry.

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/ode_system.h"

namespace quadmr {

// The columns of `p` in groups no two columns of which share a row (greedy colouring in
// column order).  owner[g][i] = the column of group g with row i in the pattern, or -1.
struct ColumnGroups {
  std::vector<std::vector<int>> columns;
  std::vector<std::vector<int>> owner;
};
inline ColumnGroups GroupColumns(const SparsityPattern& p) {
  ColumnGroups g;
  for (int j = 0; j < p.n; ++j) {
    const int first = p.col_start[static_cast<size_t>(j)], last = p.col_start[static_cast<size_t>(j) + 1];
    size_t c = 0;
    for (; c < g.columns.size(); ++c) {
      bool free = true;
      for (int k = first; k < last && free; ++k) free = g.owner[c][static_cast<size_t>(p.row_index[static_cast<size_t>(k)])] < 0;
      if (free) break;
    }
    if (c == g.columns.size()) {
      g.columns.emplace_back();
      g.owner.emplace_back(static_cast<size_t>(p.n), -1);
    }
    g.columns[c].push_back(j);
    for (int k = first; k < last; ++k) g.owner[c][static_cast<size_t>(p.row_index[static_cast<size_t>(k)])] = j;
  }
  return g;
}

// "" when the n x n pattern `p` with `values` (one per slot) is df/dy of `eval` at y
// (eval(y, out) writes all n entries of f(y)); otherwise one line, prefixed by `what`:
//   the pattern's size or structure is wrong ("is 4 x 4 but the system has 5 states");
//   an entry outside the pattern is non-zero (|dF| > 1e-6 max(1, max |values|)):
//     "misses entry (i, j) = v found by central differences at t = ..."
//   with check_values, an entry inside differs from central differences by more than
//   1e-5 max(1, |fd|): "entry (i, j) = a but central differences give b".
template <int N, class Eval>
std::string ProbeSparseJacobian(const std::string& what, const SparsityPattern& p,
                                const std::vector<double>& values, const Eval& eval, int n,
                                double t, const Vector<N>& y, bool check_values) {
  if (p.n != n)
    return fmt::format("{}: the pattern is {} x {} but the system has {} states", what, p.n, p.n, n);
  try {
    p.Validate();
  } catch (const std::logic_error& e) {
    return fmt::format("{}: {}", what, e.what());
  }
  if (values.size() != static_cast<size_t>(p.nnz()))
    return fmt::format("{}: {} values for a pattern of {} entries", what, values.size(), p.nnz());
  double largest = 1.0;
  for (double v : values) largest = std::max(largest, std::abs(v));
  const double missing_threshold = 1e-6 * largest;
  const ColumnGroups groups = GroupColumns(p);
  std::vector<double> step(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) step[static_cast<size_t>(j)] = 1e-6 * std::max(1.0, std::abs(y[j]));
  Vector<N> yp = y, ym = y, fp = Vector<N>::Zero(n), fm = Vector<N>::Zero(n);
  // (f(y + s) - f(y - s)) / 2 over the columns `cols`, into d.
  auto difference = [&](const std::vector<int>& cols, Vector<N>& d) {
    yp = y;
    ym = y;
    for (int j : cols) {
      yp[j] += step[static_cast<size_t>(j)];
      ym[j] -= step[static_cast<size_t>(j)];
    }
    eval(yp, fp);
    eval(ym, fm);
    d = 0.5 * (fp - fm);
  };
  auto value_wrong = [&](double analytic, double fd) {
    return !(std::abs(analytic - fd) <= 1e-5 * std::max(1.0, std::abs(fd)));
  };
  Vector<N> d = Vector<N>::Zero(n), dj = Vector<N>::Zero(n);
  for (size_t g = 0; g < groups.columns.size(); ++g) {
    difference(groups.columns[g], d);
    bool resolve = false;
    for (int i = 0; i < n && !resolve; ++i) {
      const int j = groups.owner[g][static_cast<size_t>(i)];
      if (j < 0) {
        // A missing entry v in column k gives d_i = v h_k with h_k >= 1e-6.
        resolve = std::abs(d[i]) > missing_threshold * 1e-6;
      } else {
        const double fd = d[i] / step[static_cast<size_t>(j)];
        const double analytic = values[static_cast<size_t>(p.Find(i, j))];
        resolve = check_values ? value_wrong(analytic, fd)
                               : !(std::abs(analytic - fd) <= 1e-3 * std::max({1.0, std::abs(fd), std::abs(analytic)}));
      }
    }
    if (!resolve) continue;
    // Column by column: which entry of this group is missing (or wrong).
    for (int j : groups.columns[g]) {
      difference({j}, dj);
      for (int i = 0; i < n; ++i) {
        const double fd = dj[i] / step[static_cast<size_t>(j)];
        const int slot = p.Find(i, j);
        if (slot < 0 && std::abs(fd) > missing_threshold)
          return fmt::format("{}: the pattern misses entry ({}, {}) = {:.6g} found by central "
                             "differences at t = {} (add it to the pattern)",
                             what, i, j, fd, t);
        if (slot >= 0 && check_values && value_wrong(values[static_cast<size_t>(slot)], fd))
          return fmt::format("{}: entry ({}, {}) = {:.6g} but central differences give {:.6g} at t = {}",
                             what, i, j, values[static_cast<size_t>(slot)], fd, t);
      }
    }
  }
  return {};
}

}  // namespace quadmr
