#include "vild/envs/mujoco/legacy_inertia.h"

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

namespace vild {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct GeomMass {
  double volume_exact;   // MuJoCo 2.2.2's volume
  double volume_legacy;  // MuJoCo 1.50's volume
  double unit_inertia[3];  // legacy principal moments per unit mass, in the geom frame
};

GeomMass GeomVolumes(const mjModel* m, int g) {
  const double* s = m->geom_size + 3 * g;
  GeomMass gm{};
  switch (m->geom_type[g]) {
    case mjGEOM_SPHERE: {
      const double r = s[0];
      gm.volume_exact = gm.volume_legacy = 4.0 / 3.0 * kPi * r * r * r;
      gm.unit_inertia[0] = gm.unit_inertia[1] = gm.unit_inertia[2] = 0.4 * r * r;
      break;
    }
    case mjGEOM_CAPSULE: {
      const double r = s[0], half = s[1];
      gm.volume_exact = kPi * r * r * (2.0 * half + 4.0 / 3.0 * r);
      const double height = 2.0 * half + r;  // 1.50: a cylinder of length 2h + r
      gm.volume_legacy = kPi * r * r * height;
      gm.unit_inertia[0] = gm.unit_inertia[1] = (3.0 * r * r + height * height) / 12.0;
      gm.unit_inertia[2] = r * r / 2.0;
      break;
    }
    case mjGEOM_CYLINDER: {
      const double r = s[0], height = 2.0 * s[1];
      gm.volume_exact = gm.volume_legacy = kPi * r * r * height;
      gm.unit_inertia[0] = gm.unit_inertia[1] = (3.0 * r * r + height * height) / 12.0;
      gm.unit_inertia[2] = r * r / 2.0;
      break;
    }
    case mjGEOM_BOX: {
      gm.volume_exact = gm.volume_legacy = 8.0 * s[0] * s[1] * s[2];
      gm.unit_inertia[0] = (s[1] * s[1] + s[2] * s[2]) / 3.0;
      gm.unit_inertia[1] = (s[0] * s[0] + s[2] * s[2]) / 3.0;
      gm.unit_inertia[2] = (s[0] * s[0] + s[1] * s[1]) / 3.0;
      break;
    }
    case mjGEOM_ELLIPSOID: {
      gm.volume_exact = gm.volume_legacy = 4.0 / 3.0 * kPi * s[0] * s[1] * s[2];
      gm.unit_inertia[0] = (s[1] * s[1] + s[2] * s[2]) / 5.0;
      gm.unit_inertia[1] = (s[0] * s[0] + s[2] * s[2]) / 5.0;
      gm.unit_inertia[2] = (s[0] * s[0] + s[1] * s[1]) / 5.0;
      break;
    }
    default:
      throw std::invalid_argument("legacy inertia: geom " + std::to_string(g) + " has unsupported type " +
                                  std::to_string(m->geom_type[g]));
  }
  return gm;
}

}  // namespace

std::vector<BodyInertial> ComputeLegacyInertia(const mjModel* m, double total_mass) {
  std::vector<BodyInertial> out(m->nbody);
  double legacy_total = 0.0;
  for (int b = 0; b < m->nbody; ++b) {
    BodyInertial& bi = out[b];
    bi.mass = m->body_mass[b];
    for (int k = 0; k < 3; ++k) bi.ipos[k] = m->body_ipos[3 * b + k];
    for (int k = 0; k < 4; ++k) bi.iquat[k] = m->body_iquat[4 * b + k];
    for (int k = 0; k < 3; ++k) bi.inertia[k] = m->body_inertia[3 * b + k];

    const int first = m->body_geomadr[b], count = m->body_geomnum[b];
    bool has_capsule = false;
    double volume_exact = 0.0;
    for (int g = first; g < first + count; ++g) {
      if (m->geom_type[g] == mjGEOM_CAPSULE) has_capsule = true;
      if (m->geom_type[g] != mjGEOM_PLANE) volume_exact += GeomVolumes(m, g).volume_exact;
    }
    if (b == 0 || !has_capsule || volume_exact <= 0.0) {
      legacy_total += bi.mass;
      continue;
    }
    const double density = m->body_mass[b] / volume_exact;  // includes any settotalmass scaling

    // Mass, centre of mass, then the summed tensor about it (parallel-axis rule).
    double mass = 0.0, com[3] = {0, 0, 0};
    for (int g = first; g < first + count; ++g) {
      const double mg = density * GeomVolumes(m, g).volume_legacy;
      mass += mg;
      for (int k = 0; k < 3; ++k) com[k] += mg * m->geom_pos[3 * g + k];
    }
    for (double& c : com) c /= mass;

    if (count == 1) {  // lone capsule: inertial frame = geom frame
      const int g = first;
      const GeomMass gm = GeomVolumes(m, g);
      bi.mass = mass;
      for (int k = 0; k < 3; ++k) bi.ipos[k] = m->geom_pos[3 * g + k];
      for (int k = 0; k < 4; ++k) bi.iquat[k] = m->geom_quat[4 * g + k];
      for (int k = 0; k < 3; ++k) bi.inertia[k] = mass * gm.unit_inertia[k];
    } else {
      double tensor[9] = {0};
      for (int g = first; g < first + count; ++g) {
        const GeomMass gm = GeomVolumes(m, g);
        const double mg = density * gm.volume_legacy;
        double rot[9];
        mju_quat2Mat(rot, m->geom_quat + 4 * g);
        const double d[3] = {m->geom_pos[3 * g] - com[0], m->geom_pos[3 * g + 1] - com[1],
                             m->geom_pos[3 * g + 2] - com[2]};
        const double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        for (int i = 0; i < 3; ++i) {
          for (int j = 0; j < 3; ++j) {
            double rir = 0.0;  // (R diag(I) R^T)_ij
            for (int k = 0; k < 3; ++k) rir += rot[3 * i + k] * mg * gm.unit_inertia[k] * rot[3 * j + k];
            tensor[3 * i + j] += rir + mg * ((i == j ? dd : 0.0) - d[i] * d[j]);
          }
        }
      }
      double eigval[3], eigvec[9], quat[4];
      mju_eig3(eigval, eigvec, quat, tensor);
      bi.mass = mass;
      for (int k = 0; k < 3; ++k) bi.ipos[k] = com[k];
      for (int k = 0; k < 4; ++k) bi.iquat[k] = quat[k];
      for (int k = 0; k < 3; ++k) bi.inertia[k] = eigval[k];
    }
    legacy_total += bi.mass;
  }

  if (total_mass > 0.0) {  // settotalmass: one factor for every body's mass and inertia
    const double scale = total_mass / legacy_total;
    for (BodyInertial& bi : out) {
      bi.mass *= scale;
      for (double& v : bi.inertia) v *= scale;
    }
  }
  return out;
}

void ApplyLegacyInertia(mjModel* m, double total_mass) {
  const std::vector<BodyInertial> legacy = ComputeLegacyInertia(m, total_mass);
  for (int b = 0; b < m->nbody; ++b) {
    m->body_mass[b] = legacy[b].mass;
    for (int k = 0; k < 3; ++k) m->body_ipos[3 * b + k] = legacy[b].ipos[k];
    for (int k = 0; k < 4; ++k) m->body_iquat[4 * b + k] = legacy[b].iquat[k];
    for (int k = 0; k < 3; ++k) m->body_inertia[3 * b + k] = legacy[b].inertia[k];
  }
  std::unique_ptr<mjData, decltype(&mj_deleteData)> d(mj_makeData(m), mj_deleteData);
  mj_setConst(m, d.get());
}

}  // namespace vild
