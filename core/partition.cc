#include "core/partition.h"

#include <algorithm>

#include "core/errors.h"

namespace quadmr {

Partition MakePartition(const std::string& name, const std::vector<std::string>& fast_states,
                        const std::vector<std::string>& state_names, const std::string& field) {
  Partition p{name, static_cast<int>(state_names.size()), 0};
  for (const auto& s : fast_states) {
    auto it = std::find(state_names.begin(), state_names.end(), s);
    if (it == state_names.end()) ThrowUnknownChoice(field, s, state_names);
    p.fast.insert(static_cast<int>(it - state_names.begin()));
  }
  return p;
}

std::vector<std::string> FastStateNames(const Partition& p,
                                        const std::vector<std::string>& state_names) {
  std::vector<std::string> out;
  for (int i = 0; i < p.dim; ++i)
    if (p.is_fast(i)) out.push_back(state_names[i]);
  return out;
}

}  // namespace quadmr
