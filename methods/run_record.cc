#include "methods/run_record.h"

#include <fmt/format.h>

namespace quadmr {

std::string RunStatus::Describe(const std::vector<std::string>& state_names) const {
  if (ok) return "ok";
  std::string s = fmt::format("failed at t = {:.6g}: {}", t_fail, reason);
  if (y_fail.size() > 0) {
    s += "; state:";
    for (Eigen::Index i = 0; i < y_fail.size(); ++i) {
      const std::string name =
          i < static_cast<Eigen::Index>(state_names.size()) ? state_names[i] : std::to_string(i);
      s += fmt::format(" {}={:.6g}", name, y_fail[i]);
    }
  }
  return s;
}

}  // namespace quadmr
