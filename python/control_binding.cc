#include "control_binding.h"

#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <vector>

#include "core/errors.h"
#include "simulation/config.h"
#include "control/control_table.h"
#include "control/application.h"
#include "control/predictor_registry.h"

namespace py = pybind11;

namespace quadmr::python {
namespace {

// One experiment: the settings as `quadmr control`'s --config and --set, run with the
// GIL released, written to `out` when given; the result as JSON text (quadmr.control
// decodes it): summary.json's content plus every run's row and e_x(t) of the first seed.
std::string Control(const Registry& registry, const std::optional<std::string>& config_file,
                    const std::vector<std::string>& sets, const std::optional<std::string>& out) {
  if (out && out->empty()) throw InputError("out: must name a results directory (got an empty path)");
  control::ControlRunOptions options =
      control::ParseControlRun(registry, LoadConfigTable(config_file, sets));
  control::ControlRun run;
  {
    py::gil_scoped_release released;
    run = control::RunControl(options);
    if (out) control::WriteControlRun(run, *out);
  }
  nlohmann::json result = run.Summary();
  nlohmann::json rows = nlohmann::json::array();
  for (size_t k = 0; k < run.runs.size(); ++k) {
    const control::ExperimentResult& r = run.runs[k];
    nlohmann::json row = {{"seed", run.first_seed + static_cast<int>(k)},
                          {"status", r.status},
                          {"reason", r.reason},
                          {"held_s", r.held_s},
                          {"measurements", r.measurements},
                          {"predictor_failures", r.predictor_failures},
                          {"rhs_per_tick", r.rhs_per_tick},
                          {"tick_us_median", r.tick_us_median},
                          {"prediction_error", r.prediction_error},
                          {"prediction_error_v", r.prediction_error_v}};
    for (size_t a = 0; a < control::kErrorAxes.size(); ++a) {
      row[std::string("rmse_") + control::kErrorAxes[a]] = r.rmse[a];
      row[std::string("iae_") + control::kErrorAxes[a]] = r.iae[a];
    }
    rows.push_back(std::move(row));
  }
  result["rows"] = std::move(rows);
  result["t"] = run.runs.front().trace_t;
  result["e_x"] = run.runs.front().trace_e_x;
  return result.dump();
}

}  // namespace

void BindControl(py::module_& m, std::function<std::shared_ptr<const Registry>()> registry) {
  m.def(
      "_control",
      [registry](const std::optional<std::string>& config, const std::vector<std::string>& sets,
                 const std::optional<std::string>& out) {
        const std::shared_ptr<const Registry> snapshot = registry();
        return Control(*snapshot, config, sets, out);
      },
      py::arg("config"), py::arg("sets"), py::arg("out"));
  m.def("predictors", [] {
    py::dict d;
    for (const auto& p : control::PredictorCatalog()) {
      py::dict e;
      e["description"] = p.description;
      e["model"] = p.traits.model;
      e["uses_dt_m"] = p.traits.uses_dt_m;
      e["multirate"] = p.traits.multirate;
      d[py::str(p.name)] = e;
    }
    return d;
  }, "the control application's predictors (quadmr control --help), by name");
}

}  // namespace quadmr::python
