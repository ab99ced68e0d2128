#pragma once
// A partition of a model's states into fast and slow (SPEC 1.5).

#include <string>
#include <vector>

#include "core/ode_system.h"

namespace quadmr {

struct Partition {
  std::string name;
  int dim = 0;
  ComponentMask fast = 0;

  ComponentMask all() const { return AllComponents(dim); }
  ComponentMask slow() const { return all() & ~fast; }
  int fast_count() const { return CountComponents(fast); }
  int slow_count() const { return CountComponents(slow()); }
  bool is_fast(int i) const { return (fast & Bit(i)) != 0; }
};

// Builds a partition from fast state names; an unknown name throws InputError listing
// the valid ones.  `field` names the config field in the message.
Partition MakePartition(const std::string& name, const std::vector<std::string>& fast_states,
                        const std::vector<std::string>& state_names,
                        const std::string& field = "partition");
std::vector<std::string> FastStateNames(const Partition& p,
                                        const std::vector<std::string>& state_names);

}  // namespace quadmr
