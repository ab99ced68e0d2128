#include "core/ode_system.h"

#include <algorithm>
#include <bit>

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

}  // namespace quadmr
