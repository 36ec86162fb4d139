// The extension module: one init, the error mapping (bad input -> ValueError, files -> OSError).
#include <pybind11/pybind11.h>

#include "bindings.h"
#include "vild/core/runtime.h"
#include "vild/data/dataset.h"

PYBIND11_MODULE(_vild, m) {
  m.doc() = "vild: imitation learning from diverse-quality demonstrations (C++ core)";
  // The CLI's process settings (one OpenBLAS thread, glibc's trim threshold): the same speed and, because
  // OpenBLAS's sums depend on its thread count, the same numbers as `vild train`.
  vild::ConfigureRuntime();
  // DatasetError: bad or inconsistent data (a message naming file, field and row) -> ValueError.
  pybind11::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const vild::data::DatasetError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  vild::python::BindEnvs(m);
  vild::python::BindData(m);
  vild::python::BindPolicy(m);
  vild::python::BindTrain(m);
}
