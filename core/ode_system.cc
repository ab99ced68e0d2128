#include "core/ode_system.h"

#include <algorithm>
#include <bit>
#include <stdexcept>
#include <string>

namespace quadmr {

namespace {
constexpr int kWord = 64;
}  // namespace

ComponentSet ComponentSet::Range(int first, int count) {
  ComponentSet s;
  for (int i = first; i < first + count; ++i) s.insert(i);
  return s;
}

ComponentSet ComponentSet::All(int dim) { return Range(0, dim); }

void ComponentSet::insert(int i) {
  if (i < kWord) {
    low_ |= Bit(i);
    return;
  }
  const auto w = static_cast<size_t>(i / kWord - 1);
  if (high_.size() <= w) high_.resize(w + 1, 0);
  high_[w] |= Bit(i % kWord);
}

int ComponentSet::count() const {
  int n = std::popcount(low_);
  for (auto w : high_) n += std::popcount(w);
  return n;
}

ComponentSet ComponentSet::Complement(int dim) const {
  ComponentSet c = All(dim);
  c.low_ &= ~low_;
  for (size_t w = 0; w < std::min(c.high_.size(), high_.size()); ++w) c.high_[w] &= ~high_[w];
  c.Trim();
  return c;
}

ComponentMask ComponentSet::Block(int first, int n) const {
  // Two words hold the block at most; shift them into place.
  auto word = [&](int w) -> std::uint64_t {
    if (w == 0) return low_;
    const auto k = static_cast<size_t>(w - 1);
    return k < high_.size() ? high_[k] : 0;
  };
  const int w = first / kWord, shift = first % kWord;
  std::uint64_t bits = word(w) >> shift;
  if (shift != 0) bits |= word(w + 1) << (kWord - shift);
  return n >= kWord ? bits : (bits & AllComponents(n));
}

void ComponentSet::Trim() {
  while (!high_.empty() && high_.back() == 0) high_.pop_back();
}

ComponentSet operator|(const ComponentSet& a, const ComponentSet& b) {
  ComponentSet s = a.high_.size() >= b.high_.size() ? a : b;
  const ComponentSet& other = a.high_.size() >= b.high_.size() ? b : a;
  s.low_ |= other.low_;
  for (size_t w = 0; w < other.high_.size(); ++w) s.high_[w] |= other.high_[w];
  return s;
}

ComponentSet operator&(const ComponentSet& a, const ComponentSet& b) {
  ComponentSet s;
  s.low_ = a.low_ & b.low_;
  s.high_.resize(std::min(a.high_.size(), b.high_.size()));
  for (size_t w = 0; w < s.high_.size(); ++w) s.high_[w] = a.high_[w] & b.high_[w];
  s.Trim();
  return s;
}

bool operator==(const ComponentSet& a, const ComponentSet& b) {
  return a.low_ == b.low_ && a.high_ == b.high_;
}

SparsityPattern SparsityPattern::Dense(int n) {
  SparsityPattern p;
  p.n = n;
  p.col_start.resize(static_cast<size_t>(n) + 1);
  p.row_index.reserve(static_cast<size_t>(n) * static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) {
    p.col_start[static_cast<size_t>(j)] = j * n;
    for (int i = 0; i < n; ++i) p.row_index.push_back(i);
  }
  p.col_start[static_cast<size_t>(n)] = n * n;
  return p;
}

SparsityPattern SparsityPattern::FromDense(
    const Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& dense) {
  SparsityPattern p;
  p.n = static_cast<int>(dense.rows());
  for (int j = 0; j < p.n; ++j) {
    for (int i = 0; i < p.n; ++i)
      if (dense(i, j)) p.row_index.push_back(i);
    p.col_start.push_back(p.nnz());
  }
  return p;
}

int SparsityPattern::Find(int i, int j) const {
  const auto first = row_index.begin() + col_start[static_cast<size_t>(j)];
  const auto last = row_index.begin() + col_start[static_cast<size_t>(j) + 1];
  const auto it = std::lower_bound(first, last, i);
  return it != last && *it == i ? static_cast<int>(it - row_index.begin()) : -1;
}

SparsityPattern SparsityPattern::WithDiagonal(std::vector<int>* slot_map) const {
  SparsityPattern p;
  p.n = n;
  p.row_index.reserve(row_index.size() + static_cast<size_t>(n));
  if (slot_map) slot_map->assign(row_index.size(), -1);
  for (int j = 0; j < n; ++j) {
    bool diagonal_done = false;
    for (int k = col_start[static_cast<size_t>(j)]; k < col_start[static_cast<size_t>(j) + 1]; ++k) {
      const int i = row_index[static_cast<size_t>(k)];
      if (!diagonal_done && i >= j) {
        if (i > j) p.row_index.push_back(j);  // the missing diagonal, in row order
        diagonal_done = true;
      }
      if (slot_map) (*slot_map)[static_cast<size_t>(k)] = p.nnz();
      p.row_index.push_back(i);
    }
    if (!diagonal_done) p.row_index.push_back(j);
    p.col_start.push_back(p.nnz());
  }
  return p;
}

void SparsityPattern::Validate() const {
  auto fail = [](const std::string& why) { throw std::logic_error("SparsityPattern: " + why); };
  if (n < 0 || col_start.size() != static_cast<size_t>(n) + 1) fail("col_start needs n + 1 entries");
  if (col_start.front() != 0 || col_start.back() != nnz()) fail("col_start must run from 0 to nnz");
  for (int j = 0; j < n; ++j) {
    const int first = col_start[static_cast<size_t>(j)], last = col_start[static_cast<size_t>(j) + 1];
    if (last < first) fail("col_start must not decrease (column " + std::to_string(j) + ")");
    for (int k = first; k < last; ++k) {
      const int i = row_index[static_cast<size_t>(k)];
      if (i < 0 || i >= n) fail("row index out of range in column " + std::to_string(j));
      if (k > first && i <= row_index[static_cast<size_t>(k) - 1])
        fail("rows must increase within column " + std::to_string(j));
    }
  }
}

}  // namespace quadmr
