#pragma once
// A partition of a model's states into fast and slow (SPEC 1.5).

#include <string>
#include <vector>

#include "core/ode_system.h"

namespace quadmr {

struct Partition {
  std::string name;
  int dim = 0;
  ComponentSet fast;

  ComponentSet all() const { return ComponentSet::All(dim); }
  ComponentSet slow() const { return fast.Complement(dim); }
  int fast_count() const { return fast.count(); }
  int slow_count() const { return dim - fast_count(); }
  bool is_fast(int i) const { return fast.has(i); }
};

// Builds a partition from fast state names; an unknown name throws InputError listing
// the valid ones.  `field` names the config field in the message.
Partition MakePartition(const std::string& name, const std::vector<std::string>& fast_states,
                        const std::vector<std::string>& state_names,
                        const std::string& field = "partition");
std::vector<std::string> FastStateNames(const Partition& p,
                                        const std::vector<std::string>& state_names);

}  // namespace quadmr
