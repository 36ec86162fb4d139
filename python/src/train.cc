// Training from Python: the code path of `vild train` / `vild rl` (il::SetUpRun, the trainer, il::FinishRun), so a
// run started here writes the run directory the CLI writes. The GIL is released while C++ trains; a progress
// callback, if given, is called with the GIL held after each logged row.
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include <torch/torch.h>

#include "bindings.h"
#include "vild/il/run.h"

namespace py = pybind11;

namespace vild::python {

namespace {

py::dict Train(const std::string& algo, const std::string& env, const std::string& demos, int64_t steps,
               uint64_t seed, const std::string& out, const std::string& rl, const std::vector<std::string>& overrides,
               const std::string& config, const std::string& resume, int threads, const py::object& progress) {
  il::RunRequest req;
  req.method = resume.empty() ? (algo == "rl" ? std::string() : algo) : std::string();
  req.rl = rl;
  req.env = env;
  req.demos = demos;
  req.seed = seed;
  req.out = out;
  req.config = config;
  req.config_dir = VILD_CONFIG_DIR;
  req.overrides = overrides;
  if (steps > 0) req.overrides.push_back("steps=" + std::to_string(steps));
  req.resume = resume;
  torch::set_num_threads(threads);
  std::unique_ptr<il::Run> run = il::SetUpRun(req);
  if (!progress.is_none()) {
    run->trainer().set_progress_callback([progress](const rl::ProgressInfo& p) {
      py::gil_scoped_acquire gil;
      py::dict d;
      d["steps"] = p.steps;
      d["total_steps"] = p.total_steps;
      d["fps"] = p.fps;
      d["elapsed_s"] = p.elapsed_s;
      d["last_eval_return"] = p.has_eval ? py::cast(p.last_eval_return) : py::none();
      progress(d);  // an exception in the callback propagates and stops training
    });
  }
  il::RunOutcome o;
  {
    py::gil_scoped_release release;
    run->Pretrain();
    run->trainer().Run(run->resumed());
    o = il::FinishRun(*run);
  }
  py::dict r = py::module_::import("json").attr("loads")(o.report_json);
  r["run_dir"] = run->config().trainer.out_dir;
  return r;
}

}  // namespace

void BindTrain(py::module_& m) {
  m.def("train", &Train, py::arg("algo"), py::arg("env"), py::arg("demos") = "", py::arg("steps") = 0,
        py::arg("seed") = 0, py::arg("out") = "", py::arg("rl") = "", py::arg("overrides") = std::vector<std::string>{},
        py::arg("config") = "", py::arg("resume") = "", py::arg("threads") = 1, py::arg("progress") = py::none());
}

}  // namespace vild::python
