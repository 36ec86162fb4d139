// Envs and vectorised envs for Python. Steps release the GIL; observations come back as NumPy arrays the module
// owns (one copy from the env's buffer; the action array is read in place when it is float64 and C-contiguous).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <stdexcept>
#include <string>

#include "bindings.h"
#include "vild/core/rng.h"
#include "vild/env/registry.h"
#include "vild/env/vec_env.h"

namespace py = pybind11;

namespace vild::python {

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

Array Vector(const double* data, py::ssize_t n) {
  Array a(n);
  std::copy(data, data + n, a.mutable_data());
  return a;
}

Array Matrix(const double* data, py::ssize_t rows, py::ssize_t cols) {
  Array a({rows, cols});
  std::copy(data, data + rows * cols, a.mutable_data());
  return a;
}

EnvOptions Options(const std::string& inertia, const std::string& physics) {
  return EnvOptions{ParseInertiaMode(inertia), ParsePhysicsOptions(physics)};
}

py::dict SpecDict(const EnvSpec& s) {
  py::dict d;
  d["id"] = s.id;
  d["obs_low"] = s.observation_space.low;
  d["obs_high"] = s.observation_space.high;
  d["act_low"] = s.action_space.low;
  d["act_high"] = s.action_space.high;
  d["max_episode_steps"] = s.max_episode_steps;
  d["dt"] = s.dt;
  d["reward_threshold"] = s.reward_threshold;
  d["physics"] = s.physics;
  return d;
}

class PyEnv {
 public:
  PyEnv(const std::string& id, const std::string& inertia, const std::string& physics)
      : env_(MakeEnv(id, Options(inertia, physics))) {}
  py::dict spec() const { return SpecDict(env_->spec()); }
  Array Reset(std::optional<uint64_t> seed) {
    Array obs(env_->obs_dim());
    {
      py::gil_scoped_release release;
      env_->Reset(Span<double>(obs.mutable_data(), static_cast<size_t>(env_->obs_dim())), seed);
    }
    return obs;
  }
  py::tuple Step(const Array& action) {
    if (action.ndim() != 1 || action.shape(0) != env_->act_dim()) {
      throw std::invalid_argument(env_->spec().id + ": action must have shape (" + std::to_string(env_->act_dim()) +
                                  ",), got " + ShapeText(action));
    }
    Array obs(env_->obs_dim());
    StepResult r;
    {
      py::gil_scoped_release release;
      r = env_->Step(Span<const double>(action.data(), static_cast<size_t>(env_->act_dim())),
                     Span<double>(obs.mutable_data(), static_cast<size_t>(env_->obs_dim())));
    }
    return py::make_tuple(obs, r.reward, r.terminated, r.truncated);
  }
  EnvState GetState() const { return env_->GetState(); }
  void SetState(const EnvState& s) { env_->SetState(s); }
  int64_t elapsed_steps() const { return env_->elapsed_steps(); }

  static std::string ShapeText(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
    return s + (a.ndim() == 1 ? ",)" : ")");
  }

 private:
  std::unique_ptr<Env> env_;
};

class PyVecEnv {
 public:
  PyVecEnv(const std::string& id, int num_envs, int num_threads, uint64_t seed, const std::string& inertia,
           const std::string& physics)
      : vec_(MakeVecEnv(id, num_envs, seed, num_threads, Options(inertia, physics))) {}
  py::dict spec() const { return SpecDict(vec_->spec()); }
  int num_envs() const { return vec_->num_envs(); }
  Array Reset() {
    const std::vector<double>* obs;
    {
      py::gil_scoped_release release;
      obs = &vec_->Reset();
    }
    return Matrix(obs->data(), vec_->num_envs(), vec_->spec().obs_dim());
  }
  py::tuple Step(const Array& actions) {
    const int n = vec_->num_envs(), a = vec_->spec().act_dim(), o = vec_->spec().obs_dim();
    if (actions.ndim() != 2 || actions.shape(0) != n || actions.shape(1) != a) {
      throw std::invalid_argument(vec_->spec().id + ": actions must have shape (" + std::to_string(n) + ", " +
                                  std::to_string(a) + "), got " + PyEnv::ShapeText(actions));
    }
    const VecStep* s;
    {
      py::gil_scoped_release release;
      s = &vec_->Step(Span<const double>(actions.data(), static_cast<size_t>(n) * a));
    }
    py::array_t<bool> term(n), trunc(n), mask(n);
    for (int i = 0; i < n; ++i) {
      term.mutable_data()[i] = s->terminated[i] != 0;
      trunc.mutable_data()[i] = s->truncated[i] != 0;
      mask.mutable_data()[i] = s->done(i);
    }
    py::dict info;
    info["final_observation"] = Matrix(s->final_obs.data(), n, o);
    info["_final_observation"] = mask;
    info["episode_return"] = Vector(s->episode_return.data(), n);
    py::array_t<int64_t> len(n);
    std::copy(s->episode_length.begin(), s->episode_length.end(), len.mutable_data());
    info["episode_length"] = len;
    return py::make_tuple(Matrix(s->obs.data(), n, o), Vector(s->reward.data(), n), term, trunc, info);
  }

 private:
  std::unique_ptr<VecEnv> vec_;
};

}  // namespace

void BindEnvs(py::module_& m) {
  m.def("env_ids", [] { return RegisteredEnvIds(); }, "Registered env ids");
  m.def("seed_for", [](uint64_t seed, uint64_t index) { return SeedFor(seed, index); }, py::arg("seed"),
        py::arg("index"), "The seed of env `index` of a VecEnv seeded with `seed`");
  py::class_<EnvState>(m, "EnvState", "An env's full state (physics, RNG, step count), from get_state()")
      .def_readonly("elapsed_steps", &EnvState::elapsed_steps)
      .def_readwrite("physics", &EnvState::physics, "The env's physics state (MuJoCo: time, qpos, qvel, act, "
                     "qacc_warmstart, ctrl, x_lagged), settable to step from a given state")
      .def_readwrite("needs_reset", &EnvState::needs_reset);
  py::class_<PyEnv>(m, "Env")
      .def(py::init<const std::string&, const std::string&, const std::string&>(), py::arg("id"),
           py::arg("inertia") = "legacy", py::arg("physics") = "")
      .def_property_readonly("spec", &PyEnv::spec)
      .def("reset", &PyEnv::Reset, py::arg("seed") = py::none())
      .def("step", &PyEnv::Step, py::arg("action"))
      .def("get_state", &PyEnv::GetState)
      .def("set_state", &PyEnv::SetState, py::arg("state"))
      .def_property_readonly("elapsed_steps", &PyEnv::elapsed_steps);
  py::class_<PyVecEnv>(m, "VecEnv")
      .def(py::init<const std::string&, int, int, uint64_t, const std::string&, const std::string&>(), py::arg("id"),
           py::arg("num_envs"), py::arg("num_threads") = 1, py::arg("seed") = 0, py::arg("inertia") = "legacy",
           py::arg("physics") = "")
      .def_property_readonly("spec", &PyVecEnv::spec)
      .def_property_readonly("num_envs", &PyVecEnv::num_envs)
      .def("reset", &PyVecEnv::Reset)
      .def("step", &PyVecEnv::Step, py::arg("actions"));
}

}  // namespace vild::python
