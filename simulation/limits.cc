#include "simulation/limits.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <string>

#include "core/errors.h"

namespace quadmr {

namespace {

double CoresOnline() {
  const long cores = sysconf(_SC_NPROCESSORS_ONLN);
  return cores > 0 ? static_cast<double>(cores) : 1.0;
}

// Doubles, not integers, throughout: a product like 1e300 / 1e-12 must compare with a
// limit without overflowing (SPEC 6.5: whole-number checks never overflow).
// Shown with 3 significant digits, unless that makes the two look equal (issue 37:
// "1e+07 rows > limits.max_output_rows = 1e+07" for 10000001): then, whole numbers, both
// as integers.
bool WholeNumber(double v) { return std::isfinite(v) && v == std::floor(v) && std::abs(v) < 1e15; }

void Require(double value, const std::string& what, const char* unit, const char* key,
             double limit) {
  if (value <= limit) return;  // (NaN is refused too)
  if (WholeNumber(value) && WholeNumber(limit) &&
      fmt::format("{:.3g}", value) == fmt::format("{:.3g}", limit))
    throw InputError(fmt::format("{} = {:.0f} {} > limits.{} = {:.0f}", what, value, unit, key,
                                 limit));
  throw InputError(fmt::format("{} = {:.3g} {} > limits.{} = {:.3g}", what, value, unit, key,
                               limit));
}

}  // namespace

void Limits::RequireSteps(double steps, const std::string& what) const {
  Require(steps, what, "steps", "max_steps", max_steps);
}
void Limits::RequireRows(double rows, const std::string& what) const {
  Require(rows, what, "rows", "max_output_rows", max_output_rows);
}
void Limits::RequireThreads(double threads, const std::string& what) const {
  Require(threads, what, "threads", "max_threads", max_threads);
}
void Limits::RequireMemory(double bytes, const std::string& what) const {
  Require(bytes, what, "bytes", "max_memory", max_memory);
}

Limits ReadLimits(const toml::table& root) {
  Limits limits;
  limits.max_threads = 4.0 * CoresOnline();
  const toml::node* node = root.get("limits");
  if (!node) return limits;
  const toml::table* table = node->as_table();
  if (!table) throw InputError("limits: expected a table of max_steps, max_output_rows, "
                               "max_threads, max_memory, max_dense_jacobian");
  const std::vector<std::pair<const char*, double*>> keys = {
      {"max_dense_jacobian", &limits.max_dense_jacobian},
      {"max_memory", &limits.max_memory},
      {"max_output_rows", &limits.max_output_rows},
      {"max_steps", &limits.max_steps},
      {"max_threads", &limits.max_threads}};
  for (const auto& [key, value] : *table) {
    const std::string name(key.str());  // (clang 14 cannot capture a structured binding)
    const auto it = std::find_if(keys.begin(), keys.end(),
                                 [&](const auto& k) { return name == k.first; });
    if (it == keys.end())
      ThrowUnknownChoice("limits key", name, {"max_dense_jacobian", "max_memory",
                                              "max_output_rows", "max_steps", "max_threads"});
    const std::string field = std::string("limits.") + it->first;
    const auto* number = value.as_floating_point();
    const auto* integer = value.as_integer();
    if (!number && !integer)
      throw InputError(field + ": expected a number");
    const double v = number ? number->get() : static_cast<double>(integer->get());
    // Bounded above so that every product compared with a limit stays exact enough
    // and every count derived under it fits an int64.
    if (!(v >= 1 && v <= 1e15))
      throw InputError(fmt::format("{}: must be in [1, 1e15] (got {})", field, v));
    *it->second = v;
  }
  return limits;
}

void RequireRunSteps(const Limits& limits, double span, std::optional<double> macro_step,
                     const IntegratorOptions& options, int blocks) {
  if (!macro_step || !(*macro_step > 0)) return;
  const auto& parameters = FindIntegrator(options.name).parameters;
  const bool multirate =
      std::find(parameters.begin(), parameters.end(), "m") != parameters.end();
  const double per_block = blocks > 1 ? static_cast<double>(blocks) : 1.0;
  const std::string times_blocks = blocks > 1 ? " x params.N" : "";
  const double steps = span / *macro_step;
  if (multirate && options.m) {
    limits.RequireSteps(steps * *options.m * per_block, "(t_final - t0) / H x m" + times_blocks);
  } else {
    limits.RequireSteps(steps * per_block,
                        (multirate ? "(t_final - t0) / H" : "(t_final - t0) / h") + times_blocks);
  }
}

void RequireGridRows(const Limits& limits, double span, double output_dt, int columns) {
  const double rows = output_dt > 0 ? span / output_dt + 1 : 2;
  // (A denormal output_dt makes the quotient overflow: "inf rows" named nothing useful.)
  if (!std::isfinite(rows))
    throw InputError(fmt::format("output_dt: must be > 0 and at least (t_final - t0) / "
                                 "limits.max_output_rows = {:.3g} (got {:.3g})",
                                 span / limits.max_output_rows, output_dt));
  limits.RequireRows(rows, "(t_final - t0) / output_dt + 1");
  limits.RequireMemory(rows * columns * 8.0 * 2.0,
                       fmt::format("{:.3g} rows x {} columns x 8 bytes x 2", rows, columns));
}

}  // namespace quadmr
