#include "core/errors.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace quadmr {

std::string UnknownChoiceMessage(const std::string& field, const std::string& value,
                                 const std::vector<std::string>& valid) {
  return fmt::format("{}: unknown value '{}' (valid: {})", field, value, fmt::join(valid, ", "));
}

void ThrowUnknownChoice(const std::string& field, const std::string& value,
                        const std::vector<std::string>& valid) {
  throw InputError(UnknownChoiceMessage(field, value, valid));
}

}  // namespace quadmr
