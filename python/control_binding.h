#pragma once
// quadmr._core._control: the control application's entry point (control/application.h)
// for quadmr.control() (quadmr/__init__.py), kept in its own file beside module.cc.

#include <pybind11/pybind11.h>

#include <functional>
#include <memory>

#include "simulation/registry.h"

namespace quadmr::python {

// `registry` gives the registry a call runs on (the module's snapshot).
void BindControl(pybind11::module_& m, std::function<std::shared_ptr<const Registry>()> registry);

}  // namespace quadmr::python
