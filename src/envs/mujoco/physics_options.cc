#include "vild/envs/mujoco/physics_options.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

namespace vild {

namespace {

template <typename E>
using Names = std::vector<std::pair<const char*, E>>;

const Names<PhysicsIntegrator>& IntegratorNames() {
  static const Names<PhysicsIntegrator> n = {{"model", PhysicsIntegrator::kModel},
                                             {"euler", PhysicsIntegrator::kEuler},
                                             {"rk4", PhysicsIntegrator::kRk4},
                                             {"implicit", PhysicsIntegrator::kImplicit}};
  return n;
}
const Names<PhysicsSolver>& SolverNames() {
  static const Names<PhysicsSolver> n = {{"model", PhysicsSolver::kModel},
                                         {"pgs", PhysicsSolver::kPgs},
                                         {"cg", PhysicsSolver::kCg},
                                         {"newton", PhysicsSolver::kNewton}};
  return n;
}
const Names<PhysicsToggle>& ToggleNames() {
  static const Names<PhysicsToggle> n = {
      {"model", PhysicsToggle::kModel}, {"on", PhysicsToggle::kOn}, {"off", PhysicsToggle::kOff}};
  return n;
}

template <typename E>
E ParseName(const Names<E>& names, const std::string& key, const std::string& value) {
  std::string accepted;
  for (const auto& [name, e] : names) {
    if (value == name) return e;
    accepted += (accepted.empty() ? "" : ", ") + std::string(name);
  }
  throw std::invalid_argument("physics: " + key + "='" + value + "' is unknown; expected one of " + accepted);
}

template <typename E>
const char* NameOf(const Names<E>& names, E e) {
  for (const auto& [name, v] : names) {
    if (v == e) return name;
  }
  return "?";
}

std::string Trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

}  // namespace

bool PhysicsOptions::IsModelDefault() const { return ToString().empty(); }

std::string PhysicsOptions::ToString() const {
  std::ostringstream s;
  s.precision(17);
  const char* sep = "";
  if (integrator != PhysicsIntegrator::kModel) s << sep << "integrator=" << NameOf(IntegratorNames(), integrator), sep = ",";
  if (solver != PhysicsSolver::kModel) s << sep << "solver=" << NameOf(SolverNames(), solver), sep = ",";
  if (iterations > 0) s << sep << "iterations=" << iterations, sep = ",";
  if (tolerance >= 0) s << sep << "tolerance=" << tolerance, sep = ",";
  if (warmstart != PhysicsToggle::kModel) s << sep << "warmstart=" << NameOf(ToggleNames(), warmstart), sep = ",";
  if (solimp_midpoint >= 0) s << sep << "solimp_midpoint=" << solimp_midpoint, sep = ",";
  if (solimp_power >= 0) s << sep << "solimp_power=" << solimp_power;
  return s.str();
}

void PhysicsOptions::Validate() const {
  if (iterations < 0) {
    throw std::invalid_argument("physics: iterations=" + std::to_string(iterations) + " must be >= 1 (0: the model's)");
  }
  if (!std::isfinite(tolerance)) {
    throw std::invalid_argument("physics: tolerance=" + std::to_string(tolerance) + " must be finite");
  }
  if (solimp_midpoint >= 0 && !(solimp_midpoint > 0 && solimp_midpoint < 1)) {
    throw std::invalid_argument("physics: solimp_midpoint=" + std::to_string(solimp_midpoint) + " must be in (0, 1)");
  }
  if (solimp_power >= 0 && !(solimp_power >= 1 && std::isfinite(solimp_power))) {
    throw std::invalid_argument("physics: solimp_power=" + std::to_string(solimp_power) + " must be >= 1");
  }
}

void PhysicsOptions::ApplyTo(mjModel* m) const {
  Validate();
  switch (integrator) {
    case PhysicsIntegrator::kModel: break;
    case PhysicsIntegrator::kEuler: m->opt.integrator = mjINT_EULER; break;
    case PhysicsIntegrator::kRk4: m->opt.integrator = mjINT_RK4; break;
    case PhysicsIntegrator::kImplicit: m->opt.integrator = mjINT_IMPLICIT; break;
  }
  switch (solver) {
    case PhysicsSolver::kModel: break;
    case PhysicsSolver::kPgs: m->opt.solver = mjSOL_PGS; break;
    case PhysicsSolver::kCg: m->opt.solver = mjSOL_CG; break;
    case PhysicsSolver::kNewton: m->opt.solver = mjSOL_NEWTON; break;
  }
  if (iterations > 0) m->opt.iterations = iterations;
  if (tolerance >= 0) m->opt.tolerance = tolerance;
  if (warmstart == PhysicsToggle::kOn) m->opt.disableflags &= ~mjDSBL_WARMSTART;
  if (warmstart == PhysicsToggle::kOff) m->opt.disableflags |= mjDSBL_WARMSTART;
  if (solimp_midpoint >= 0 || solimp_power >= 0) {
    const std::pair<mjtNum*, int> tables[] = {{m->geom_solimp, m->ngeom}, {m->jnt_solimp, m->njnt},
                                              {m->dof_solimp, m->nv},     {m->pair_solimp, m->npair},
                                              {m->eq_solimp, m->neq},     {m->tendon_solimp_lim, m->ntendon},
                                              {m->tendon_solimp_fri, m->ntendon}};
    for (const auto& [table, rows] : tables) {
      for (int i = 0; i < rows; ++i) {
        if (solimp_midpoint >= 0) table[i * mjNIMP + 3] = solimp_midpoint;
        if (solimp_power >= 0) table[i * mjNIMP + 4] = solimp_power;
      }
    }
  }
}

PhysicsOptions ParsePhysicsOptions(const std::string& text) {
  PhysicsOptions o;
  std::istringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    item = Trim(item);
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    if (eq == std::string::npos) {
      throw std::invalid_argument("physics: '" + item + "' is not key=value (keys: integrator, solver, iterations, " +
                                  "tolerance, warmstart, solimp_midpoint, solimp_power)");
    }
    const std::string key = Trim(item.substr(0, eq));
    const std::string value = Trim(item.substr(eq + 1));
    if (key == "integrator") {
      o.integrator = ParseName(IntegratorNames(), key, value);
    } else if (key == "solver") {
      o.solver = ParseName(SolverNames(), key, value);
    } else if (key == "warmstart") {
      o.warmstart = ParseName(ToggleNames(), key, value);
    } else if (key == "iterations" || key == "tolerance" || key == "solimp_midpoint" || key == "solimp_power") {
      if (value == "model") {
        if (key == "iterations") o.iterations = 0;
        if (key == "tolerance") o.tolerance = -1.0;
        if (key == "solimp_midpoint") o.solimp_midpoint = -1.0;
        if (key == "solimp_power") o.solimp_power = -1.0;
        continue;
      }
      size_t used = 0;
      double x = 0.0;
      try {
        x = std::stod(value, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != value.size() || value.empty()) {
        throw std::invalid_argument("physics: " + key + "='" + value + "' is not a number");
      }
      if (key == "iterations") {
        if (x < 1 || x != std::floor(x) || x > 1e6) {
          throw std::invalid_argument("physics: iterations='" + value + "' must be a whole number >= 1");
        }
        o.iterations = static_cast<int>(x);
      } else if (key == "solimp_midpoint") {
        if (!(x > 0 && x < 1)) throw std::invalid_argument("physics: solimp_midpoint='" + value + "' must be in (0, 1)");
        o.solimp_midpoint = x;
      } else if (key == "solimp_power") {
        if (!(x >= 1) || !std::isfinite(x)) {
          throw std::invalid_argument("physics: solimp_power='" + value + "' must be a finite number >= 1");
        }
        o.solimp_power = x;
      } else {
        if (!(x >= 0) || !std::isfinite(x)) {
          throw std::invalid_argument("physics: tolerance='" + value + "' must be a finite number >= 0");
        }
        o.tolerance = x;
      }
    } else {
      throw std::invalid_argument("physics: key '" + key +
                                  "' is unknown; expected integrator, solver, iterations, tolerance, warmstart, "
                                  "solimp_midpoint or solimp_power");
    }
  }
  return o;
}

}  // namespace vild
