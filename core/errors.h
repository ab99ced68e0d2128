#pragma once
#include <stdexcept>
#include <string>
#include <vector>

namespace quadmr {

// Bad input from a user (unknown name, negative step, malformed config): the CLI
// prints what() on one line and exits non-zero.  Messages name the field and, for
// names, the valid choices.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "field: unknown value 'x' (valid: a, b, c)"
std::string UnknownChoiceMessage(const std::string& field, const std::string& value,
                                 const std::vector<std::string>& valid);
[[noreturn]] void ThrowUnknownChoice(const std::string& field, const std::string& value,
                                     const std::vector<std::string>& valid);

}  // namespace quadmr
