#pragma once
// State names in bulk, for a model on a grid (issue 36): `prefix` followed by each index
// of [first, end), e.g. IndexedNames("u", 0, 1001) = u0, u1, ..., u1000, for
// ModelInfo::state_names and a partition's fast states alike.  Plain names (no brackets
// or dots): they stay bare TOML keys, so `--set initial.u7=1` and
// `partition = ["u0", "u1"]` need no quoting.  Concatenate two calls for two fields
// (the brusselator's u and v on one grid, in the order the model stores them).
// Throws InputError for an empty prefix or end < first.

#include <string>
#include <vector>

namespace quadmr {

std::vector<std::string> IndexedNames(const std::string& prefix, int first, int end);

}  // namespace quadmr
