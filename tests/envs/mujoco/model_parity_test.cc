// The project's MJCF models against the original gym 0.10.5 files, both compiled by MuJoCo 2.2.2:
// same sizes and, body by body, the same physical numbers (to 1e-9); legacy inertia against §7's tables.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "parity_util.h"
#include "vild/envs/mujoco/legacy_inertia.h"
#include "vild/envs/mujoco/tasks.h"

namespace vild {
namespace {

using testing_util::LoadGymModel;

constexpr double kTol = 1e-9;

void ExpectNear(const char* field, const double* ours, const double* gym, int n, double tol = kTol) {
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(ours[i], gym[i], tol * std::max(1.0, std::abs(gym[i]))) << field << "[" << i << "]";
  }
}
template <typename T>
void ExpectEqual(const char* field, const T* ours, const T* gym, int n) {
  for (int i = 0; i < n; ++i) EXPECT_EQ(ours[i], gym[i]) << field << "[" << i << "]";
}

void CompareModels(const mjModel* a, const mjModel* g) {
  ASSERT_EQ(a->nq, g->nq);
  ASSERT_EQ(a->nv, g->nv);
  ASSERT_EQ(a->nu, g->nu);
  ASSERT_EQ(a->nbody, g->nbody);
  ASSERT_EQ(a->njnt, g->njnt);
  ASSERT_EQ(a->ngeom, g->ngeom);
  ASSERT_EQ(a->ntendon, g->ntendon);
  // Options that change the dynamics.
  EXPECT_EQ(a->opt.timestep, g->opt.timestep);
  EXPECT_EQ(a->opt.integrator, g->opt.integrator);
  EXPECT_EQ(a->opt.solver, g->opt.solver);
  EXPECT_EQ(a->opt.iterations, g->opt.iterations);
  EXPECT_EQ(a->opt.cone, g->opt.cone);
  EXPECT_EQ(a->opt.tolerance, g->opt.tolerance);
  ExpectNear("gravity", a->opt.gravity, g->opt.gravity, 3);
  // Bodies.
  ExpectEqual("body_parentid", a->body_parentid, g->body_parentid, a->nbody);
  ExpectNear("body_mass", a->body_mass, g->body_mass, a->nbody);
  ExpectNear("body_inertia", a->body_inertia, g->body_inertia, 3 * a->nbody);
  ExpectNear("body_ipos", a->body_ipos, g->body_ipos, 3 * a->nbody);
  ExpectNear("body_iquat", a->body_iquat, g->body_iquat, 4 * a->nbody);
  ExpectNear("body_pos", a->body_pos, g->body_pos, 3 * a->nbody);
  ExpectNear("body_quat", a->body_quat, g->body_quat, 4 * a->nbody);
  // Joints and dofs.
  ExpectEqual("jnt_type", a->jnt_type, g->jnt_type, a->njnt);
  ExpectEqual("jnt_bodyid", a->jnt_bodyid, g->jnt_bodyid, a->njnt);
  ExpectEqual("jnt_limited", a->jnt_limited, g->jnt_limited, a->njnt);
  ExpectNear("jnt_axis", a->jnt_axis, g->jnt_axis, 3 * a->njnt);
  ExpectNear("jnt_pos", a->jnt_pos, g->jnt_pos, 3 * a->njnt);
  ExpectNear("jnt_range", a->jnt_range, g->jnt_range, 2 * a->njnt);
  ExpectNear("jnt_stiffness", a->jnt_stiffness, g->jnt_stiffness, a->njnt);
  ExpectNear("jnt_margin", a->jnt_margin, g->jnt_margin, a->njnt);
  ExpectNear("jnt_solref", a->jnt_solref, g->jnt_solref, mjNREF * a->njnt);
  ExpectNear("jnt_solimp", a->jnt_solimp, g->jnt_solimp, mjNIMP * a->njnt);
  ExpectNear("qpos0", a->qpos0, g->qpos0, a->nq);
  ExpectNear("dof_damping", a->dof_damping, g->dof_damping, a->nv);
  ExpectNear("dof_armature", a->dof_armature, g->dof_armature, a->nv);
  ExpectNear("dof_frictionloss", a->dof_frictionloss, g->dof_frictionloss, a->nv);
  ExpectNear("dof_invweight0", a->dof_invweight0, g->dof_invweight0, a->nv);
  // Geoms.
  ExpectEqual("geom_type", a->geom_type, g->geom_type, a->ngeom);
  ExpectEqual("geom_bodyid", a->geom_bodyid, g->geom_bodyid, a->ngeom);
  ExpectEqual("geom_contype", a->geom_contype, g->geom_contype, a->ngeom);
  ExpectEqual("geom_conaffinity", a->geom_conaffinity, g->geom_conaffinity, a->ngeom);
  ExpectEqual("geom_condim", a->geom_condim, g->geom_condim, a->ngeom);
  ExpectNear("geom_size", a->geom_size, g->geom_size, 3 * a->ngeom);
  ExpectNear("geom_pos", a->geom_pos, g->geom_pos, 3 * a->ngeom);
  ExpectNear("geom_quat", a->geom_quat, g->geom_quat, 4 * a->ngeom);
  ExpectNear("geom_friction", a->geom_friction, g->geom_friction, 3 * a->ngeom);
  ExpectNear("geom_margin", a->geom_margin, g->geom_margin, a->ngeom);
  ExpectNear("geom_gap", a->geom_gap, g->geom_gap, a->ngeom);
  ExpectNear("geom_solref", a->geom_solref, g->geom_solref, mjNREF * a->ngeom);
  ExpectNear("geom_solimp", a->geom_solimp, g->geom_solimp, mjNIMP * a->ngeom);
  ExpectNear("geom_solmix", a->geom_solmix, g->geom_solmix, a->ngeom);
  // Actuators.
  ExpectEqual("actuator_trnid", a->actuator_trnid, g->actuator_trnid, 2 * a->nu);
  ExpectEqual("actuator_ctrllimited", a->actuator_ctrllimited, g->actuator_ctrllimited, a->nu);
  ExpectNear("actuator_gear", a->actuator_gear, g->actuator_gear, 6 * a->nu);
  ExpectNear("actuator_ctrlrange", a->actuator_ctrlrange, g->actuator_ctrlrange, 2 * a->nu);
  ExpectNear("actuator_gainprm", a->actuator_gainprm, g->actuator_gainprm, mjNGAIN * a->nu);
  ExpectNear("actuator_biasprm", a->actuator_biasprm, g->actuator_biasprm, mjNBIAS * a->nu);
  // Tendons (Humanoid's two passive ones).
  ExpectNear("tendon_stiffness", a->tendon_stiffness, g->tendon_stiffness, a->ntendon);
  ExpectNear("tendon_damping", a->tendon_damping, g->tendon_damping, a->ntendon);
  ExpectEqual("tendon_limited", a->tendon_limited, g->tendon_limited, a->ntendon);
}

class ModelParityTest : public testing::TestWithParam<const MujocoTask* (*)()> {
 protected:
  const MujocoTask& task() const { return *GetParam()(); }
};

TEST_P(ModelParityTest, ModernModelMatchesGymModelTo1e9) {
  auto ours = MujocoModel::Get(task(), MujocoOptions{InertiaMode::kModern});
  auto gym = LoadGymModel(task(), InertiaMode::kModern);
  CompareModels(ours->get(), gym.get());
}

TEST_P(ModelParityTest, LegacyModelMatchesGymModelWithLegacyInertiaTo1e9) {
  auto ours = MujocoModel::Get(task(), MujocoOptions{InertiaMode::kLegacy});
  auto gym = LoadGymModel(task(), InertiaMode::kLegacy);
  CompareModels(ours->get(), gym.get());
}

const MujocoTask* HalfCheetahP() { return &HalfCheetahTask(); }
const MujocoTask* AntP() { return &AntTask(); }
const MujocoTask* Walker2dP() { return &Walker2dTask(); }
const MujocoTask* HopperP() { return &HopperTask(); }
const MujocoTask* HumanoidP() { return &HumanoidTask(); }

INSTANTIATE_TEST_SUITE_P(Tasks, ModelParityTest,
                         testing::Values(&HalfCheetahP, &AntP, &Walker2dP, &HopperP, &HumanoidP),
                         [](const testing::TestParamInfo<const MujocoTask* (*)()>& p) {
                           std::string name = p.param()->asset;
                           return name.substr(0, name.find('.'));
                         });

// --- Legacy inertia against environments.md §7 (6 significant digits) ---

struct LegacyRow {
  double mass;
  double com[3];
  double full[6];  // Ixx Iyy Izz Ixy Ixz Iyz about the COM, body frame
};

// Rows for bodies 1..nbody-1, in body order.
const std::vector<LegacyRow>& LegacyTable(const std::string& asset) {
  static const std::vector<LegacyRow> cheetah = {
      {6.360313, {0.149138, 0, 0.0248563}, {0.0248192, 0.894454, 0.876364, 0, -0.0786398, 0}},
      {1.535248, {0.1, 0, -0.13}, {0.0101525, 0.0152558, 0.00672751, 0, 0.00659708, 0}},
      {1.580940, {-0.14, 0, -0.07}, {0.00460685, 0.0166083, 0.0136741, 0, -0.00593421, 0}},
      {1.069191, {0.03, 0, -0.097}, {0.00513746, 0.00544432, 0.00143806, 0, 0.00110876, 0}},
      {1.425587, {-0.07, 0, -0.12}, {0.00964957, 0.0123185, 0.00417721, 0, -0.00466139, 0}},
      {1.178851, {0.065, 0, -0.09}, {0.00527672, 0.0071627, 0.0031332, 0, 0.00275673, 0}},
      {0.849869, {0.045, 0, -0.07}, {0.00226192, 0.00289975, 0.00153699, 0, 0.000932315, 0}},
  };
  const LegacyRow torso{0.327249, {0, 0, 0}, {0.00818123, 0.00818123, 0.00818123, 0, 0, 0}};
  auto seg = [](double sx, double sy, double mass, double c, double ixx, double izz, double ixy) {
    return LegacyRow{mass, {sx * c, sy * c, 0}, {ixx, ixx, izz, sx * sy * ixy, 0, 0}};
  };
  static const std::vector<LegacyRow> ant = [&] {
    std::vector<LegacyRow> rows = {torso};
    const double signs[4][2] = {{1, 1}, {-1, 1}, {-1, -1}, {1, -1}};
    for (const auto& s : signs) {
      rows.push_back(seg(s[0], s[1], 0.036477, 0.1, 0.000287643, 0.00045856, -0.000170917));
      rows.push_back(seg(s[0], s[1], 0.036477, 0.1, 0.000287643, 0.00045856, -0.000170917));
      rows.push_back(seg(s[0], s[1], 0.064911, 0.2, 0.00128338, 0.00235904, -0.00107566));
    }
    return rows;
  }();
  static const std::vector<LegacyRow> walker = {
      {3.534292, {0, 0, 0}, {0.0618501, 0.0618501, 0.00441786, 0, 0, 0}},
      {3.926991, {0, 0, -0.225}, {0.0842667, 0.0842667, 0.00490874, 0, 0, 0}},
      {2.714336, {0, 0, 0}, {0.0670441, 0.0670441, 0.00217147, 0, 0, 0}},
      {2.940531, {-0.1, 0, 0.1}, {0.00529296, 0.0192115, 0.0192115, 0, 0, 0}},
      {3.926991, {0, 0, -0.225}, {0.0842667, 0.0842667, 0.00490874, 0, 0, 0}},
      {2.714336, {0, 0, 0}, {0.0670441, 0.0670441, 0.00217147, 0, 0, 0}},
      {2.940531, {-0.1, 0, 0.1}, {0.00529296, 0.0192115, 0.0192115, 0, 0, 0}},
  };
  static const std::vector<LegacyRow> hopper = {
      walker[0], walker[1], walker[2],
      {5.089380, {-0.065, 0, 0.1}, {0.00916088, 0.0904637, 0.0904637, 0, 0, 0}},
  };
  static const std::vector<LegacyRow> humanoid = {
      {8.322079, {-0.00244621, 0, 0.0403624}, {0.159056, 0.147625, 0.0332165, 0, -0.00326458, 0}},
      {2.035752, {0, 0, 0}, {0.00732871, 0.00366435, 0.00732871, 0, 0, 0}},
      {5.852787, {-0.02, 0, 0}, {0.0376529, 0.0237038, 0.0376529, 0, 0, 0}},
      {4.525556, {0, 0.005, -0.17}, {0.0644581, 0.0644094, 0.00819467, 0, 0, 0.00165481}},
      {2.632494, {0, 0, -0.15}, {0.0283002, 0.0283002, 0.00316031, 0, 0, 0}},
      {1.767146, {0, 0, 0.1}, {0.00397608, 0.00397608, 0.00397608, 0, 0, 0}},
      {4.525556, {0, -0.005, -0.17}, {0.0644581, 0.0644094, 0.00819467, 0, 0, -0.00165481}},
      {2.632494, {0, 0, -0.15}, {0.0283002, 0.0283002, 0.00316031, 0, 0, 0}},
      {1.767146, {0, 0, 0.1}, {0.00397608, 0.00397608, 0.00397608, 0, 0, 0}},
      {1.594060, {0.08, -0.08, -0.08}, {0.00975655, 0.00975655, 0.00975655, 0.00424065, 0.00424065, -0.00424065}},
      {1.198343, {0.110134, 0.110134, 0.110134}, {0.0087477, 0.0087477, 0.0087477, -0.00406457, -0.00406457, -0.00406457}},
      {1.594060, {0.08, 0.08, -0.08}, {0.00975655, 0.00975655, 0.00975655, -0.00424065, 0.00424065, 0.00424065}},
      {1.198343, {0.110134, -0.110134, 0.110134}, {0.0087477, 0.0087477, 0.0087477, 0.00406457, -0.00406457, 0.00406457}},
  };
  if (asset == "half_cheetah.xml") return cheetah;
  if (asset == "ant.xml") return ant;
  if (asset == "walker2d.xml") return walker;
  if (asset == "hopper.xml") return hopper;
  return humanoid;
}

TEST_P(ModelParityTest, LegacyInertiaMatchesSection7TablesTo6Digits) {
  auto legacy = MujocoModel::Get(task(), MujocoOptions{InertiaMode::kLegacy});
  const mjModel* m = legacy->get();
  const std::vector<LegacyRow>& table = LegacyTable(task().asset);
  ASSERT_EQ(static_cast<int>(table.size()), m->nbody - 1);
  double total = 0.0;
  for (int b = 1; b < m->nbody; ++b) {
    const LegacyRow& row = table[b - 1];
    total += m->body_mass[b];
    EXPECT_NEAR(m->body_mass[b], row.mass, 2e-6 * row.mass + 1e-6) << "body " << b << " mass";
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(m->body_ipos[3 * b + k], row.com[k], 2e-6) << "body " << b << " com";
    // Full tensor in the body frame: R diag(I) R^T.
    double rot[9];
    mju_quat2Mat(rot, m->body_iquat + 4 * b);
    double full[3][3];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        full[i][j] = 0.0;
        for (int k = 0; k < 3; ++k) full[i][j] += rot[3 * i + k] * m->body_inertia[3 * b + k] * rot[3 * j + k];
      }
    }
    const double got[6] = {full[0][0], full[1][1], full[2][2], full[0][1], full[0][2], full[1][2]};
    double scale = 0.0;
    for (double v : row.full) scale = std::max(scale, std::abs(v));
    for (int k = 0; k < 6; ++k) {
      EXPECT_NEAR(got[k], row.full[k], 1e-5 * scale) << "body " << b << " inertia element " << k;
    }
  }
  if (task().total_mass > 0) {
    EXPECT_NEAR(total, task().total_mass, 1e-9);
  }
}

TEST(LegacyInertiaTest, TotalsMatchSection7) {
  auto total = [](const MujocoTask& t, InertiaMode mode) {
    const mjModel* m = MujocoModel::Get(t, MujocoOptions{mode})->get();
    double s = 0.0;
    for (int b = 0; b < m->nbody; ++b) s += m->body_mass[b];
    return s;
  };
  EXPECT_NEAR(total(HumanoidTask(), InertiaMode::kLegacy), 39.646, 1e-3);
  EXPECT_NEAR(total(HumanoidTask(), InertiaMode::kModern), 42.12, 1e-2);
  EXPECT_NEAR(total(AntTask(), InertiaMode::kLegacy), 0.8787, 1e-4);
  EXPECT_NEAR(total(AntTask(), InertiaMode::kModern), 0.9109, 1e-4);
  EXPECT_NEAR(total(HalfCheetahTask(), InertiaMode::kLegacy), 14.0, 1e-9);
}

TEST(LegacyInertiaTest, LoneCapsuleKeepsItsGeomFrame) {
  const mjModel* m = MujocoModel::Get(Walker2dTask(), MujocoOptions{InertiaMode::kLegacy})->get();
  const int foot = mj_name2id(m, mjOBJ_BODY, "foot");
  const int geom = m->body_geomadr[foot];
  for (int k = 0; k < 4; ++k) EXPECT_EQ(m->body_iquat[4 * foot + k], m->geom_quat[4 * geom + k]);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(m->body_ipos[3 * foot + k], m->geom_pos[3 * geom + k]);
  // Axis last: diag(I_t, I_t, I_axial), I_axial = m r^2 / 2 with r = 0.06.
  EXPECT_NEAR(m->body_inertia[3 * foot + 2], m->body_mass[foot] * 0.06 * 0.06 / 2, 1e-15);
}

}  // namespace
}  // namespace vild
