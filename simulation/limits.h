#pragma once
// Work bounds (SPEC 6.5): a run whose steps, output rows, threads or memory would pass
// a limit is refused before it starts, with the product named
// ("(t_final - t0) / h = 5e+12 steps > limits.max_steps = 1e+09").  The defaults are
// what a laptop survives; a config raises or lowers them in its [limits] table.

#include <optional>
#include <string>
#include <toml++/toml.h>

#include "methods/integrator_registry.h"

namespace quadmr {

struct Limits {
  // Integration steps of one run (fast steps for a multirate method: each costs at
  // least one RHS evaluation, so this bounds the RHS evaluations from below).
  double max_steps = 1e9;
  double max_output_rows = 1e7;  // stored and written rows of one run
  double max_threads = 0;        // 0: 4 x the cores online (set by ReadLimits)
  double max_memory = 4.0 * 1024 * 1024 * 1024;  // bytes one run may hold
  // Bytes of a dense Newton matrix (linear_solver = dense): past it dense is refused
  // with the matrix size named, and klu or gmres named instead (SPEC 4.9).
  double max_dense_jacobian = 2.0 * 1024 * 1024 * 1024;

  // Each throws InputError "WHAT = VALUE UNIT > limits.KEY = LIMIT" when value passes
  // the limit; `what` names the product, e.g. "(t_final - t0) / h".
  void RequireSteps(double steps, const std::string& what) const;
  void RequireRows(double rows, const std::string& what) const;
  void RequireThreads(double threads, const std::string& what) const;
  void RequireMemory(double bytes, const std::string& what) const;
};

// The [limits] table of a config (every key optional, each a number in [1, 1e15]);
// unknown keys and bad values are InputError naming the field.
Limits ReadLimits(const toml::table& root);

// The steps one run takes over `span` with the integrator's macro step (nullopt:
// adaptive, unknown before the run, so not bounded here; SUNDIALS' own mxstep bounds
// each output interval) and, for a multirate method, m fast steps per macro step.
// Refused past limits.max_steps, naming the product.
// A model of `blocks` identical blocks (the swarm's N vehicles) evaluates every block in
// each step: the bound is on steps x blocks ("... x params.N").
void RequireRunSteps(const Limits& limits, double span, std::optional<double> macro_step,
                     const IntegratorOptions& options, int blocks = 1);

// Rows (and their memory, `columns` doubles each, stored twice while a run records)
// of an output grid over `span` every `output_dt` (<= 0: only the end point).
void RequireGridRows(const Limits& limits, double span, double output_dt, int columns);

}  // namespace quadmr
