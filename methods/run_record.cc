#include "methods/run_record.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

namespace quadmr {

std::string RunStatus::Describe(const std::vector<std::string>& state_names) const {
  if (ok) return "ok";
  std::string s = fmt::format("failed at t = {:.6g}: {}", t_fail, reason);
  if (y_fail.size() > 0) {
    // At most the 10 components largest in magnitude (non-finite first), in state
    // order: a swarm's 120,000 states made a 1.5 MB line (issue 26).
    constexpr Eigen::Index kShown = 10;
    std::vector<Eigen::Index> order(static_cast<size_t>(y_fail.size()));
    std::iota(order.begin(), order.end(), Eigen::Index{0});
    const auto size = [&](Eigen::Index i) {
      return std::isfinite(y_fail[i]) ? std::abs(y_fail[i])
                                      : std::numeric_limits<double>::infinity();
    };
    const bool all = y_fail.size() <= kShown;
    if (!all) {
      std::partial_sort(order.begin(), order.begin() + kShown, order.end(),
                        [&](Eigen::Index a, Eigen::Index b) { return size(a) > size(b); });
      order.resize(static_cast<size_t>(kShown));
      std::sort(order.begin(), order.end());
    }
    s += all ? "; state:" : fmt::format("; the {} largest of {} states:", kShown, y_fail.size());
    for (const Eigen::Index i : order) {
      const std::string name =
          i < static_cast<Eigen::Index>(state_names.size()) ? state_names[i] : std::to_string(i);
      s += fmt::format(" {}={:.6g}", name, y_fail[i]);
    }
  }
  return s;
}

}  // namespace quadmr
