#pragma once
// A partition of a model's states into fast and slow (SPEC 1.5).

#include <string>
#include <string_view>
#include <vector>

#include "core/ode_system.h"

namespace quadmr {

struct Partition {
  std::string name;
  int dim = 0;
  ComponentSet fast;
  // An additive split f = fS + fF over the whole state (core/additive_split.h): the
  // split's name, partition "split:<split>"; `fast` is then empty.  Empty for a
  // component partition.
  std::string split = {};  // (a default, so Partition{name, dim, fast} stays warning-free)

  ComponentSet all() const { return ComponentSet::All(dim); }
  ComponentSet slow() const { return fast.Complement(dim); }
  int fast_count() const { return fast.count(); }
  int slow_count() const { return dim - fast_count(); }
  bool is_fast(int i) const { return fast.has(i); }
  bool is_additive_split() const { return !split.empty(); }
};

// `partition = "split:NAME"` names the model's additive split NAME.
inline constexpr std::string_view kSplitPrefix = "split:";
inline bool IsSplitPartitionName(std::string_view name) { return name.starts_with(kSplitPrefix); }
// The partition selecting the additive split `split` of a model of dimension `dim`.
inline Partition AdditiveSplitPartition(const std::string& split, int dim) {
  return Partition{std::string(kSplitPrefix) + split, dim, ComponentSet{}, split};
}

// Builds a partition from fast state names; an unknown name throws InputError listing
// the valid ones.  `field` names the config field in the message.
Partition MakePartition(const std::string& name, const std::vector<std::string>& fast_states,
                        const std::vector<std::string>& state_names,
                        const std::string& field = "partition");
std::vector<std::string> FastStateNames(const Partition& p,
                                        const std::vector<std::string>& state_names);

}  // namespace quadmr
