// Trained policies for Python: a policy file (`vild rl` / `vild train`: policy.pt, best_model.pt) applied to a
// batch of observations. Greedy actions come in env units, as `vild eval` uses them; sampled ones are the
// policy's [-1, 1] actions scaled by the action bound, as the training rollouts are.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <filesystem>
#include <memory>
#include <string>

#include <ATen/CPUGeneratorImpl.h>

#include "bindings.h"
#include "vild/env/registry.h"
#include "vild/rl/agent.h"

namespace py = pybind11;

namespace vild::python {

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

class PyPolicy {
 public:
  PyPolicy(const std::string& path, const std::string& env, uint64_t seed)
      : spec_(MakeEnv(env)->spec()), gen_(at::detail::createCPUGenerator(seed)) {
    if (!std::filesystem::exists(path)) {
      PyErr_SetString(PyExc_FileNotFoundError, (path + ": no such file").c_str());
      throw py::error_already_set();
    }
    runner_ = rl::LoadPolicyFile(path, spec_);
  }

  // obs: (B, obs_dim) or (obs_dim,) -> actions (B, act_dim) or (act_dim,).
  Array Call(const Array& obs, bool deterministic) {
    const int o = spec_.obs_dim(), a = spec_.act_dim();
    const bool single = obs.ndim() == 1;
    if (!(single ? obs.shape(0) == o : obs.ndim() == 2 && obs.shape(1) == o)) {
      throw py::value_error("observations must have shape (B, " + std::to_string(o) + ") or (" + std::to_string(o) +
                            ",) for " + spec_.id);
    }
    const py::ssize_t b = single ? 1 : obs.shape(0);
    Array out = single ? Array(a) : Array({b, static_cast<py::ssize_t>(a)});
    const double* in = obs.data();
    double* act = out.mutable_data();
    {
      py::gil_scoped_release release;
      for (py::ssize_t i = 0; i < b; ++i) {
        if (deterministic) {
          runner_->ActGreedy(in + i * o, act + i * a);
        } else {
          runner_->Act(in + i * o, false, gen_, act + i * a);
          for (int j = 0; j < a; ++j) act[i * a + j] *= spec_.action_space.high[static_cast<size_t>(j)];
        }
      }
    }
    return out;
  }

  const EnvSpec& spec() const { return spec_; }

 private:
  EnvSpec spec_;
  at::Generator gen_;
  std::unique_ptr<rl::PolicyRunner> runner_;
};

}  // namespace

void BindPolicy(py::module_& m) {
  py::class_<PyPolicy>(m, "Policy")
      .def(py::init<const std::string&, const std::string&, uint64_t>(), py::arg("path"), py::arg("env"),
           py::arg("seed") = 0)
      .def("__call__", &PyPolicy::Call, py::arg("obs"), py::arg("deterministic") = true)
      .def_property_readonly("env_id", [](const PyPolicy& p) { return p.spec().id; });
}

}  // namespace vild::python
