// Model perturbations reach MuJoCo's model as intended, checked against MuJoCo's own
// computations: the gravity load and the centre of mass it computes, the mass matrix of
// the same robot with the payload as a body of its own, the friction of the contacts it
// makes and the passive joint forces.
#include "sim/model_perturbation.h"

#include <gtest/gtest.h>

#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "hal/robot_types.h"
#include "sim/sim_world.h"
#include "terrain_scenes/scene_generator.h"
#include "test_support/test_paths.h"

namespace stride::sim {
namespace {

using Model = std::unique_ptr<mjModel, void (*)(mjModel*)>;
using Data = std::unique_ptr<mjData, void (*)(mjData*)>;

Model LoadXml(const std::string& path) {
  char error[1000] = "";
  Model m(mj_loadXML(path.c_str(), nullptr, error, sizeof(error)), mj_deleteModel);
  EXPECT_TRUE(m) << error;
  return m;
}

Model Robot() { return LoadXml(testing::SourcePath("models/anymal/anymal.xml")); }

std::array<int, hal::kNumJoints> LegDofs(const mjModel* m) {
  std::array<int, hal::kNumJoints> dofs{};
  for (int j = 0; j < hal::kNumJoints; ++j) dofs[j] = m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, hal::kJointNames[j])];
  return dofs;
}

Model Perturbed(const scenario::PerturbationOptions& p) {
  Model m = Robot();
  ApplyModelPerturbations(p, mj_name2id(m.get(), mjOBJ_BODY, "base"), LegDofs(m.get()).data(), m.get());
  return m;
}

// mj_forward at the stand keyframe with `qvel` (default zero); the robot floats (no terrain)
Data Forward(const mjModel* m, const std::vector<double>& qvel = {}) {
  Data d(mj_makeData(m), mj_deleteData);
  mj_resetDataKeyframe(m, d.get(), mj_name2id(m, mjOBJ_KEY, "stand"));
  for (size_t i = 0; i < qvel.size(); ++i) d->qvel[i] = qvel[i];
  mj_forward(m, d.get());
  return d;
}

constexpr double kBaseMass = 26.373;  // kg, models/anymal/anymal.xml

TEST(ModelPerturbation, BaseMassScaleChangesTheMassMuJoCoWeighs) {
  scenario::PerturbationOptions p;
  p.base_mass_scale = 1.1;
  const Model nominal = Robot(), heavy = Perturbed(p);
  const int base = mj_name2id(heavy.get(), mjOBJ_BODY, "base");
  EXPECT_NEAR(heavy->body_mass[base], 1.1 * kBaseMass, 1e-12);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(heavy->body_inertia[3 * base + i], 1.1 * nominal->body_inertia[3 * base + i], 1e-12);
  EXPECT_NEAR(mj_getTotalmass(heavy.get()) - mj_getTotalmass(nominal.get()), 0.1 * kBaseMass, 1e-9);
  EXPECT_NEAR(heavy->body_subtreemass[base], mj_getTotalmass(heavy.get()), 1e-9);
  // the gravity load of the floating robot (free joint z) is its weight
  const double g = -nominal->opt.gravity[2];
  EXPECT_NEAR(Forward(heavy.get())->qfrc_bias[2], g * mj_getTotalmass(heavy.get()), 1e-6);
  EXPECT_NEAR(Forward(heavy.get())->qfrc_bias[2] - Forward(nominal.get())->qfrc_bias[2], g * 0.1 * kBaseMass, 1e-6);
}

TEST(ModelPerturbation, ComOffsetMovesTheRobotsCentreOfMass) {
  scenario::PerturbationOptions p;
  p.base_com_offset_m = {0.04, -0.02, 0.01};
  const Model nominal = Robot(), shifted = Perturbed(p);
  const Data a = Forward(nominal.get()), b = Forward(shifted.get());
  const int base = mj_name2id(nominal.get(), mjOBJ_BODY, "base");
  const double total = mj_getTotalmass(nominal.get());
  // the keyframe's base is level (identity rotation): base frame = world axes
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(b->subtree_com[3 * base + i] - a->subtree_com[3 * base + i], p.base_com_offset_m[i] * kBaseMass / total,
                1e-12)
        << i;
  }
  EXPECT_NEAR(mj_getTotalmass(shifted.get()), total, 1e-12);
}

// the same robot with the payload as a welded child body of its own (MuJoCo composes the
// rigid body's inertia itself): the same mass matrix and bias forces
TEST(ModelPerturbation, PayloadActsAsARigidlyAttachedMass) {
  scenario::PerturbationOptions p;
  p.payload = scenario::Payload{6.0, {0.15, -0.05, 0.12}};
  const Model merged = Perturbed(p);

  std::string xml = testing::ReadFile(testing::SourcePath("models/anymal/anymal.xml"));
  const std::string anchor = "<freejoint name=\"base\"/>";
  ASSERT_NE(xml.find(anchor), std::string::npos);
  xml.insert(xml.find(anchor) + anchor.size(),
             "<body name=\"payload\" pos=\"0.15 -0.05 0.12\"><inertial pos=\"0 0 0\" mass=\"6\" "
             "diaginertia=\"1e-12 1e-12 1e-12\"/></body>");
  const std::string path = testing::ScratchDir() + "/anymal_payload.xml";
  std::ofstream(path) << xml;
  // the include-free robot file has no relative paths: it loads from anywhere
  const Model with_body = LoadXml(path);
  ASSERT_EQ(with_body->nv, merged->nv);

  const std::vector<double> qvel = {0.3, -0.2, 0.1, 0.7, -0.4, 0.5, 1, -2, 3, -1, 2, -3, 0.5, 1, -1, 2, 0.2, -0.7};
  const Data a = Forward(merged.get(), qvel), b = Forward(with_body.get(), qvel);
  std::vector<mjtNum> ma(merged->nv * merged->nv), mb(ma.size());
  mj_fullM(merged.get(), ma.data(), a->qM);
  mj_fullM(with_body.get(), mb.data(), b->qM);
  for (size_t i = 0; i < ma.size(); ++i) EXPECT_NEAR(ma[i], mb[i], 1e-9) << "qM entry " << i;
  for (int i = 0; i < merged->nv; ++i) EXPECT_NEAR(a->qfrc_bias[i], b->qfrc_bias[i], 1e-8) << "bias " << i;
  EXPECT_NEAR(mj_getTotalmass(merged.get()), mj_getTotalmass(with_body.get()), 1e-9);
}

TEST(ModelPerturbation, JointDampingAndFrictionReplaceTheModels) {
  scenario::PerturbationOptions p;
  p.joint_damping = 3.5;
  p.joint_frictionloss = 0.7;
  const Model m = Perturbed(p);
  const auto dofs = LegDofs(m.get());
  std::vector<double> qvel(m->nv, 0.0);
  for (int j = 0; j < hal::kNumJoints; ++j) qvel[dofs[j]] = 0.1 * (j + 1);
  const Data d = Forward(m.get(), qvel);
  for (int j = 0; j < hal::kNumJoints; ++j) {
    EXPECT_EQ(m->dof_damping[dofs[j]], 3.5);
    EXPECT_EQ(m->dof_frictionloss[dofs[j]], 0.7);
    // MuJoCo's passive force of a damped joint
    EXPECT_NEAR(d->qfrc_passive[dofs[j]], -3.5 * qvel[dofs[j]], 1e-12) << hal::kJointNames[j];
  }
  // the free joint keeps the model's (no damping)
  for (int i = 0; i < 6; ++i) EXPECT_EQ(m->dof_damping[i], 0.0);
}

// the friction of the contacts MuJoCo makes when the standing robot settles on the ground
TEST(ModelPerturbation, FrictionScaleReachesTheFootContacts) {
  scenes::SceneParams flat;
  const std::string scene =
      scenes::WriteScene(flat, testing::ScratchDir(), testing::SourcePath("models/anymal/anymal.xml"));
  for (const double scale : {1.0, 0.5}) {
    WorldOptions o;
    o.perturbations.friction_scale = scale;
    SimWorld world(scene, o);
    world.SetInitialPose({});
    // the damped robot sinks onto its feet until all four touch
    const hal::JointCommand damping = hal::MakeDampingCommand(1, 1, 2.0);
    hal::RobotState s;
    for (int i = 0; i < 200; ++i) {
      ASSERT_EQ(world.Step(damping, world.time()), StepStatus::kOk);
      world.FillState(s);
      if (s.truth.foot_contact == std::array<std::uint8_t, hal::kNumLegs>{1, 1, 1, 1}) break;
    }
    ASSERT_EQ(s.truth.foot_contact, (std::array<std::uint8_t, hal::kNumLegs>{1, 1, 1, 1})) << "all four feet touch";
    const mjData* d = world.data();
    for (int c = 0; c < d->ncon; ++c) EXPECT_NEAR(d->contact[c].friction[0], 0.8 * scale, 1e-12);
    const int ground = mj_name2id(world.model(), mjOBJ_GEOM, "ground");
    EXPECT_NEAR(world.model()->geom_friction[3 * ground], 0.8 * scale, 1e-12);
  }
}

TEST(ModelPerturbation, NoBaseBodyIsAnError) {
  Model m = Robot();
  const auto dofs = LegDofs(m.get());
  EXPECT_THROW(ApplyModelPerturbations({}, 0, dofs.data(), m.get()), std::invalid_argument);
}

}  // namespace
}  // namespace stride::sim
