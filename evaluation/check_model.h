#pragma once
// The contract checks of one registered model (issue 23; `quadmr check-model NAME`),
// the same ones tests/contract_test.cc runs on every built-in model and a user's
// program runs on its own model in one line:
//
//   const quadmr::ModelCheckReport report = quadmr::CheckModel(registry, "my-model");
//   std::cout << quadmr::FormatModelChecks(report);
//   if (!report.passed()) return 1;
//
// Each check is a row: its name, pass / FAIL / skip, and a one-line detail (what was
// compared and the worst case found).  The checks, in this order:
//   rhs      finite RHS at the start of every scenario (and at a perturbed state);
//   jacobian the Jacobian against central differences of the RHS;
//   pattern  the Jacobian pattern (and a sparse pattern's values) covering the Jacobian;
//   partitions  slow + fast = full for every registered partition;
//   imex     the IMEX explicit part: zero off its components, its Jacobian against
//            central differences;
//   splits   additive splits fS + fF = f (issue 28's capability; the place for it is
//            CheckAdditiveSplits in check_model.cc).

#include <string>
#include <vector>

#include "simulation/registry.h"

namespace quadmr {

struct ModelCheck {
  enum class Result { kPass, kFail, kSkip };
  std::string name;         // rhs, jacobian, pattern, partitions, imex, splits
  std::string description;  // what the check compares
  Result result = Result::kSkip;
  std::string detail;       // one line
};

struct ModelCheckReport {
  std::string model;
  std::vector<ModelCheck> checks;
  bool passed() const;  // no check failed
  const ModelCheck& check(const std::string& name) const;  // throws std::out_of_range
};

// Runs every check on `model` at its registry defaults (default scenario, airframe,
// [params]); partitions at the default [params].  Throws InputError for an unknown
// model; a check that throws is reported as failed with the message.
ModelCheckReport CheckModel(const Registry& registry, const std::string& model);

// The report as a table, one row per check, and a closing line.
std::string FormatModelChecks(const ModelCheckReport& report);

}  // namespace quadmr
