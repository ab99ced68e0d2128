#pragma once
// Named choices of the control study's options (vehicle interface, mission, eq. (4)
// horizon): one table per option gives both directions, and an unknown name throws
// InputError listing the valid ones.

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "core/errors.h"

namespace quadmr::control {

template <class E>
using ChoiceTable = std::vector<std::pair<std::string, E>>;

template <class E>
E ChoiceFromName(const ChoiceTable<E>& table, const std::string& field, const std::string& name) {
  std::vector<std::string> valid;
  for (const auto& [n, value] : table) {
    if (n == name) return value;
    valid.push_back(n);
  }
  std::sort(valid.begin(), valid.end());
  ThrowUnknownChoice(field, name, valid);
}

template <class E>
std::string ChoiceName(const ChoiceTable<E>& table, E value) {
  for (const auto& [n, v] : table)
    if (v == value) return n;
  return "?";
}

}  // namespace quadmr::control
