#include "core/errors.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace quadmr {

std::string EscapeControl(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '\n') out += "\\n";
    else if (c == '\r') out += "\\r";
    else if (c == '\t') out += "\\t";
    else if (c == '\0') out += "\\0";
    else if (byte < 0x20 || byte == 0x7f) out += fmt::format("\\x{:02x}", byte);
    else out += c;
  }
  return out;
}

std::string UnknownChoiceMessage(const std::string& field, const std::string& value,
                                 const std::vector<std::string>& valid) {
  return fmt::format("{}: unknown value '{}' (valid: {})", field, EscapeControl(value),
                     fmt::join(valid, ", "));
}

void ThrowUnknownChoice(const std::string& field, const std::string& value,
                        const std::vector<std::string>& valid) {
  throw InputError(UnknownChoiceMessage(field, value, valid));
}

}  // namespace quadmr
