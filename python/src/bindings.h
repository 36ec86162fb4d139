#pragma once
// The `vild._vild` extension module (pybind11): the C++ envs, datasets and policies for Python, thin. Each file
// binds one area; module.cc ties them together and maps C++ errors to Python exceptions.

#include <pybind11/pybind11.h>

namespace vild::python {

void BindEnvs(pybind11::module_& m);
void BindData(pybind11::module_& m);
void BindPolicy(pybind11::module_& m);
void BindTrain(pybind11::module_& m);

}  // namespace vild::python
