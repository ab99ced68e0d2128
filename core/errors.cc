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

std::string EchoValue(std::string_view text) {
  constexpr size_t kShown = 200;
  if (text.size() <= kShown) return EscapeControl(text);
  // (Cut on a UTF-8 character boundary: never half a character.)
  size_t cut = kShown;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
  return fmt::format("{} ... ({} more)", EscapeControl(text.substr(0, cut)), text.size() - cut);
}

std::string UnknownChoiceMessage(const std::string& field, const std::string& value,
                                 const std::vector<std::string>& valid) {
  return fmt::format("{}: unknown value '{}' (valid: {})", field, EchoValue(value),
                     fmt::join(valid, ", "));
}

void ThrowUnknownChoice(const std::string& field, const std::string& value,
                        const std::vector<std::string>& valid) {
  throw InputError(UnknownChoiceMessage(field, value, valid));
}

}  // namespace quadmr
