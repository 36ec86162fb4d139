#pragma once
// Physics variants of the MuJoCo tasks: the mjOption settings where MuJoCo 1.50 (the paper's engine) and
// 2.2.2 (ours) may differ, selectable per run (`--set physics=solver=pgs,iterations=20`) so their effect on
// learning can be measured (issue 36, docs/benchmarks.md). The defaults leave each model's own settings,
// which reproduce VILD's recorded 1.50 transitions (environments.md §1.5).

#include <string>

#include <mujoco/mujoco.h>

namespace vild {

enum class PhysicsIntegrator { kModel, kEuler, kRk4, kImplicit };
enum class PhysicsSolver { kModel, kPgs, kCg, kNewton };
enum class PhysicsToggle { kModel, kOn, kOff };

struct PhysicsOptions {
  PhysicsIntegrator integrator = PhysicsIntegrator::kModel;
  PhysicsSolver solver = PhysicsSolver::kModel;
  int iterations = 0;        // constraint solver iterations; 0: the model's
  double tolerance = -1.0;   // solver early-termination tolerance; < 0: the model's (0 is MuJoCo's "never stop early")
  PhysicsToggle warmstart = PhysicsToggle::kModel;  // the solver's warm start from the previous step's qacc
  // The shape of the impedance curve d(r) between solimp's dmin and dmax (solimp[3], solimp[4]), for every geom,
  // joint limit, dof friction loss, pair, equality and tendon. MuJoCo 1.50's solimp had three values only; 2.0
  // made the shape a parameter, 2.2.2 fills in (0.5, 2). < 0: the model's.
  double solimp_midpoint = -1.0;
  double solimp_power = -1.0;

  bool IsModelDefault() const;
  // "key=value,..." of the settings that differ from the model's (parses back with ParsePhysicsOptions); "" if none.
  std::string ToString() const;
  // Throws std::invalid_argument naming the field and value (iterations < 0, tolerance not finite, ...).
  void Validate() const;
  // Overwrites the selected fields of m->opt; fields left at kModel keep the model's values.
  void ApplyTo(mjModel* m) const;
};

// Parses "" (all the model's) or comma-separated key=value pairs: integrator=euler|rk4|implicit,
// solver=pgs|cg|newton, iterations=N, tolerance=X, warmstart=on|off (each also accepts "model").
// Throws std::invalid_argument naming the key and value, and listing the accepted ones.
PhysicsOptions ParsePhysicsOptions(const std::string& text);

}  // namespace vild
