// Datasets for Python: load (validated, NumPy arrays and the demonstrator table) and save (the same validation,
// written to a temporary file and renamed). A missing file is FileNotFoundError; bad data a ValueError that
// names the file, field and row.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <filesystem>
#include <string>
#include <vector>

#include "bindings.h"
#include "vild/data/dataset.h"
#include "vild/data/importers.h"

namespace py = pybind11;

namespace vild::python {

namespace {

template <typename T>
py::array_t<T> ToArray(const std::vector<T>& v, py::ssize_t rows, py::ssize_t cols) {
  py::array_t<T> a = cols > 0 ? py::array_t<T>({rows, cols}) : py::array_t<T>(rows);
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::object Optional(const std::optional<double>& v) { return v ? py::cast(*v) : py::none(); }

void RequireFile(const std::string& path) {
  if (!std::filesystem::exists(path)) {
    PyErr_SetString(PyExc_FileNotFoundError, (path + ": no such file").c_str());
    throw py::error_already_set();
  }
}

py::dict DatasetDict(const data::Dataset& d);

py::dict Load(const std::string& path) {
  RequireFile(path);
  data::Dataset d;
  {
    py::gil_scoped_release release;
    d = data::LoadDataset(path);
  }
  return DatasetDict(d);
}

py::dict DatasetDict(const data::Dataset& d) {
  const py::ssize_t n = d.size(), o = d.meta.obs_dim, a = d.meta.act_dim;
  py::dict out;
  out["env_id"] = d.meta.env_id;
  out["source"] = d.meta.source;
  out["seed"] = d.meta.seed ? py::cast(*d.meta.seed) : py::none();
  out["observations"] = ToArray(d.observations, n, o);
  out["actions"] = ToArray(d.actions, n, a);
  out["next_observations"] = d.has_next_observations() ? py::object(ToArray(d.next_observations, n, o)) : py::none();
  out["rewards"] = d.has_rewards() ? py::object(ToArray(d.rewards, n, 0)) : py::none();
  out["demonstrator"] = ToArray(d.demonstrator, n, 0);
  out["episode"] = ToArray(d.episode, n, 0);
  out["step"] = ToArray(d.step, n, 0);
  std::vector<uint8_t> term(d.terminated), trunc(d.truncated);
  py::array_t<bool> t(n), u(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    t.mutable_data()[i] = term[static_cast<size_t>(i)] != 0;
    u.mutable_data()[i] = trunc[static_cast<size_t>(i)] != 0;
  }
  out["terminated"] = t;
  out["truncated"] = u;
  py::list demos;
  for (const data::DemonstratorInfo& k : d.demonstrators) {
    py::dict e;
    e["name"] = k.name;
    e["noise_type"] = k.noise_type;
    e["noise_level"] = Optional(k.noise_level);
    e["true_mean_return"] = Optional(k.true_mean_return);
    demos.append(e);
  }
  out["demonstrators"] = demos;
  return out;
}

// A (rows, cols) array of `field` (cols 0: 1-D); ValueError naming the field and the shape otherwise.
template <typename T>
std::vector<T> Column(const py::handle& value, const char* field, py::ssize_t rows, py::ssize_t cols) {
  py::array_t<T, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(value);
  } catch (const py::error_already_set&) {
  }
  if (!a) throw py::value_error(std::string(field) + ": not an array of numbers");
  const bool ok = cols > 0 ? a.ndim() == 2 && a.shape(0) == rows && a.shape(1) == cols
                           : a.ndim() == 1 && (rows < 0 || a.shape(0) == rows);
  if (!ok) {
    std::string got = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) got += (i ? ", " : "") + std::to_string(a.shape(i));
    throw py::value_error(std::string(field) + ": expected shape (" + std::to_string(rows) +
                          (cols > 0 ? ", " + std::to_string(cols) : std::string(",")) + "), got " + got + ")");
  }
  return std::vector<T>(a.data(), a.data() + a.size());
}

void Save(const std::string& path, const std::string& env_id, const py::handle& observations,
          const py::handle& actions, const py::handle& demonstrator, const py::handle& episode,
          const py::handle& terminated, const py::handle& truncated, const py::object& next_observations,
          const py::object& rewards, const py::object& step, const py::object& demonstrators,
          const std::string& source) {
  data::Dataset d;
  d.meta.env_id = env_id;
  d.meta.source = source;
  {
    auto obs = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(observations);
    auto act = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(actions);
    if (!obs || obs.ndim() != 2) throw py::value_error("observations: expected a 2-D array (N, obs_dim)");
    if (!act || act.ndim() != 2) throw py::value_error("actions: expected a 2-D array (N, act_dim)");
    d.meta.obs_dim = obs.shape(1);
    d.meta.act_dim = act.shape(1);
  }
  const py::ssize_t n = py::array::ensure(observations).shape(0);
  d.observations = Column<float>(observations, "observations", n, d.meta.obs_dim);
  d.actions = Column<float>(actions, "actions", n, d.meta.act_dim);
  d.demonstrator = Column<int32_t>(demonstrator, "demonstrator", n, 0);
  d.episode = Column<int32_t>(episode, "episode", n, 0);
  d.terminated = Column<uint8_t>(terminated, "terminated", n, 0);
  d.truncated = Column<uint8_t>(truncated, "truncated", n, 0);
  if (!next_observations.is_none()) d.next_observations = Column<float>(next_observations, "next_observations", n, d.meta.obs_dim);
  if (!rewards.is_none()) d.rewards = Column<double>(rewards, "rewards", n, 0);
  if (!step.is_none()) {
    d.step = Column<int32_t>(step, "step", n, 0);
  } else {  // 0, 1, ... within each episode
    d.step.resize(static_cast<size_t>(n));
    for (py::ssize_t i = 0; i < n; ++i) d.step[i] = i > 0 && d.episode[i] == d.episode[i - 1] ? d.step[i - 1] + 1 : 0;
  }
  int32_t k_max = -1;
  for (int32_t k : d.demonstrator) k_max = std::max(k_max, k);
  if (!demonstrators.is_none()) {
    for (const py::handle& e : demonstrators) {
      const py::dict x = py::reinterpret_borrow<py::dict>(e);
      data::DemonstratorInfo k;
      k.name = x.contains("name") ? x["name"].cast<std::string>() : "demo_" + std::to_string(d.demonstrators.size());
      if (x.contains("noise_type") && !x["noise_type"].is_none()) k.noise_type = x["noise_type"].cast<std::string>();
      if (x.contains("noise_level") && !x["noise_level"].is_none()) k.noise_level = x["noise_level"].cast<double>();
      if (x.contains("true_mean_return") && !x["true_mean_return"].is_none()) {
        k.true_mean_return = x["true_mean_return"].cast<double>();
      }
      d.demonstrators.push_back(k);
    }
  } else {
    for (int32_t k = 0; k <= k_max; ++k) d.demonstrators.push_back({"demo_" + std::to_string(k), "", {}, {}});
  }
  py::gil_scoped_release release;
  d.Validate(path);
  data::SaveDataset(d, path);
}

// `vild data import` from Python: the importer's dataset as load() gives it, with its warnings and drop counts;
// written to `out` (atomically) when given.
py::dict Import(const std::string& format, const std::string& env, const std::vector<std::string>& inputs,
                const std::string& out, const std::string& id_key, bool strict, const std::vector<std::string>& obs_keys,
                const std::vector<std::string>& group_by, bool single_demonstrator, bool realign,
                const std::string& delimiter) {
  for (const std::string& p : inputs) RequireFile(p);
  if (inputs.empty()) throw py::value_error("import: no input files");
  const data::EnvTarget target = data::EnvTargetFor(env);
  data::ImportResult r;
  {
    py::gil_scoped_release release;
    if (format == "vild-h5") {
      r = data::ImportVildH5(data::SortVildFiles(inputs), target, data::VildH5Options{realign});
    } else if (format == "d4rl") {
      r = data::ImportD4rl(inputs.at(0), target, data::D4rlOptions{id_key, strict});
    } else if (format == "robomimic") {
      r = data::ImportRobomimic(inputs.at(0), target, data::RobomimicOptions{obs_keys, group_by});
    } else if (format == "minari") {
      r = data::ImportMinari(inputs.at(0), target, data::MinariOptions{single_demonstrator});
    } else if (format == "csv") {
      if (delimiter.size() != 1) throw std::invalid_argument("import: delimiter must be one character, got '" + delimiter + "'");
      r = data::ImportCsv(inputs.at(0), target, data::CsvOptions{delimiter[0]});
    } else {
      throw std::invalid_argument("import: unknown format '" + format + "' (vild-h5, d4rl, robomimic, minari, csv)");
    }
    if (!out.empty()) data::SaveDataset(r.dataset, out);
  }
  py::dict d = DatasetDict(r.dataset);
  d["warnings"] = r.warnings;
  d["dropped_rows"] = r.dropped_rows;
  d["dropped_episodes"] = r.dropped_episodes;
  return d;
}

}  // namespace

void BindData(py::module_& m) {
  m.def("import_dataset", &Import, py::arg("format"), py::arg("env"), py::arg("inputs"), py::arg("out") = "",
        py::arg("id_key") = "", py::arg("strict") = false, py::arg("obs_keys") = std::vector<std::string>{},
        py::arg("group_by") = std::vector<std::string>{}, py::arg("single_demonstrator") = false,
        py::arg("realign") = false, py::arg("delimiter") = ",", "Import other tools' layouts (`vild data import`)");
  m.def("load_dataset", &Load, py::arg("path"), "Load and validate a native dataset file");
  m.def("save_dataset", &Save, py::arg("path"), py::arg("env_id"), py::arg("observations"), py::arg("actions"),
        py::arg("demonstrator"), py::arg("episode"), py::arg("terminated"), py::arg("truncated"),
        py::arg("next_observations") = py::none(), py::arg("rewards") = py::none(), py::arg("step") = py::none(),
        py::arg("demonstrators") = py::none(), py::arg("source") = "python",
        "Validate and write a native dataset file (temporary file, then rename)");
}

}  // namespace vild::python
