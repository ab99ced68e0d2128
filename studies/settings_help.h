#pragma once
// What each key of a study's settings table ([eigen], [work-precision], ...; SPEC 6.2)
// means and defaults to, for `quadmr study NAME --help` (issue 36: the keys were
// documented only in source comments).  One table per study, beside the catalog's key
// lists; a test checks that every catalog key has a line.

#include <string>
#include <utility>
#include <vector>

namespace quadmr {

// (key, one-line meaning with the default) of study `study`, in the catalog's key
// order; a key without a line here gets "(no description)".  Empty for an unknown study.
std::vector<std::pair<std::string, std::string>> StudySettingsDescriptions(const std::string& study);

// The text `quadmr study NAME --help` prints after the options: the study's
// description and its settings, or for "" / "all" how to list them.
std::string StudySettingsHelp(const std::string& study);

}  // namespace quadmr
