#pragma once
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace quadmr {

// Bad input from a user (unknown name, negative step, malformed config, a run past a
// limit): the CLI prints what() on one line and exits 2 (SPEC 6.5).  Messages name
// the field and, for names, the valid choices.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A file that could not be written completely (full disk, I/O error): exit 1, the
// message names the file.
class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A model that could not evaluate itself at run time (a Python right-hand side that
// raised, python/): not bad input and not a bug, but the run's numerical failure.
// Integrator::AdvanceTo turns it into a failed status at the last good point.
class ModelEvaluationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// `text` with every control character escaped (newline as \n, tab as \t, NUL as \0,
// ESC and the others as \xHH), so that an echoed value can neither split a message
// over two lines, cut it short, nor drive the terminal.
std::string EscapeControl(std::string_view text);

// A value echoed in a message: escaped as EscapeControl does and cut after its first
// 200 characters with " ... (N more)" (issue 26: a 10 MB string was echoed whole).
std::string EchoValue(std::string_view text);

// "field: unknown value 'x' (valid: a, b, c)"
std::string UnknownChoiceMessage(const std::string& field, const std::string& value,
                                 const std::vector<std::string>& valid);
[[noreturn]] void ThrowUnknownChoice(const std::string& field, const std::string& value,
                                     const std::vector<std::string>& valid);

}  // namespace quadmr
