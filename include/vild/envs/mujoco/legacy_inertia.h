#pragma once
// MuJoCo 1.50's mass and inertia rule, recomputed for a model compiled by MuJoCo 2.2.2
// (environments.md §1.5): spheres exact; a capsule counted as a solid cylinder of length 2·halflength + radius.

#include <array>
#include <vector>

#include <mujoco/mujoco.h>

namespace vild {

struct BodyInertial {
  double mass = 0.0;
  std::array<double, 3> ipos{};      // centre of mass in the body frame
  std::array<double, 4> iquat{};     // inertial frame orientation in the body frame (w, x, y, z)
  std::array<double, 3> inertia{};   // principal moments about the centre of mass
};

// Legacy inertials for bodies 0..nbody-1 of a model compiled with inertiafromgeom. Each body's density is
// recovered from its compiled mass and exact geom volumes; `total_mass` > 0 rescales like `settotalmass`.
// Frames: a body whose only geom is a capsule keeps the geom frame; several geoms are diagonalised with
// mju_eig3; bodies without capsules are unchanged (the two rules agree there).
std::vector<BodyInertial> ComputeLegacyInertia(const mjModel* m, double total_mass);

// Writes the legacy inertials into `m` and recomputes its derived constants (mj_setConst).
void ApplyLegacyInertia(mjModel* m, double total_mass);

}  // namespace vild
