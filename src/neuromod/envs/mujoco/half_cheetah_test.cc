// Half-Cheetah: the MJCF model's structure, and observation/reward against hand computations on
// scripted states (free fall in the air, where the physics is known in closed form).
#include "neuromod/envs/mujoco/half_cheetah.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "neuromod/core/error.h"
#include "neuromod/env/registry.h"
#include "neuromod/envs/mujoco/model_file.h"

namespace neuromod::envs::mujoco {
namespace {
namespace half_cheetah_test {

std::unique_ptr<HalfCheetahEnv> Make(CheetahTask task, CheetahOptions options = {}) {
  return std::make_unique<HalfCheetahEnv>(task, options);
}

TEST(HalfCheetahModel, StructureMatchesTheReferenceModel) {
  auto env = Make(CheetahTask::kDirection);
  const HalfCheetahModel& model = env->model();
  EXPECT_DOUBLE_EQ(model.timestep(), 0.01);
  EXPECT_NEAR(model.total_mass(), 14.0, 1e-9);  // settotalmass="14"
  const auto joints = model.Joints();
  const std::vector<std::string> names = {"rootx", "rootz",  "rooty", "bthigh", "bshin",
                                          "bfoot", "fthigh", "fshin", "ffoot"};
  ASSERT_EQ(joints.size(), names.size());
  for (size_t j = 0; j < names.size(); ++j) EXPECT_EQ(joints[j].name, names[j]) << j;
  EXPECT_EQ(joints[0].type, "slide");
  EXPECT_EQ(joints[1].type, "slide");
  for (size_t j = 2; j < 9; ++j) EXPECT_EQ(joints[j].type, "hinge") << j;
  for (size_t j = 0; j < 3; ++j) {
    EXPECT_FALSE(joints[j].limited);
    EXPECT_EQ(joints[j].stiffness, 0.0);
    EXPECT_EQ(joints[j].armature, 0.0);
  }
  // Ranges, stiffness, damping of the six hinges; armature is the default 0.1.
  const double expected[6][4] = {{-0.52, 1.05, 240, 6}, {-0.785, 0.785, 180, 4.5},
                                 {-0.4, 0.785, 120, 3}, {-1, 0.7, 180, 4.5},
                                 {-1.2, 0.87, 120, 3},  {-0.5, 0.5, 60, 1.5}};
  for (size_t j = 3; j < 9; ++j) {
    const auto& e = expected[j - 3];
    EXPECT_TRUE(joints[j].limited) << j;
    EXPECT_DOUBLE_EQ(joints[j].range_low, e[0]) << j;
    EXPECT_DOUBLE_EQ(joints[j].range_high, e[1]) << j;
    EXPECT_DOUBLE_EQ(joints[j].stiffness, e[2]) << j;
    EXPECT_DOUBLE_EQ(joints[j].damping, e[3]) << j;
    EXPECT_DOUBLE_EQ(joints[j].armature, 0.1) << j;
  }
  const auto actuators = model.Actuators();
  const double gears[6] = {120, 90, 60, 120, 60, 30};
  ASSERT_EQ(actuators.size(), 6u);
  for (size_t a = 0; a < 6; ++a) {
    EXPECT_EQ(actuators[a].joint, names[a + 3]) << a;
    EXPECT_DOUBLE_EQ(actuators[a].gear, gears[a]) << a;
    EXPECT_DOUBLE_EQ(actuators[a].ctrl_low, -1.0);
    EXPECT_DOUBLE_EQ(actuators[a].ctrl_high, 1.0);
  }
}

TEST(HalfCheetahModel, OneModelIsSharedByAllCopies) {
  auto a = Make(CheetahTask::kDirection);
  auto b = Make(CheetahTask::kVelocity);
  EXPECT_EQ(a->model().get(), b->model().get());
}

// Free fall: 5 m up, no contact, zero controls, all hinges at rest at their spring reference.
// Only gravity acts: MuJoCo's semi-implicit Euler gives after k steps of h = 0.01 s
// vz_k = -g h k and z_k = -g h^2 (1 + ... + k).
struct FreeFall {
  std::vector<double> qpos = {0, 5.0, 0, 0, 0, 0, 0, 0, 0};
  std::vector<double> qvel = {0, 0, 0, 0, 0, 0, 0, 0, 0};
};

TEST(HalfCheetah, ObservationOfAScriptedStateIsQposTailQvelAndTorsoFramePosition) {
  auto env = Make(CheetahTask::kDirection);
  std::vector<double> qpos = {0.3, 0.2, 0.1, -0.2, 0.3, -0.1, 0.4, -0.5, 0.25};
  std::vector<double> qvel = {1.0, -0.5, 0.25, 2.0, -1.0, 0.5, -2.0, 1.5, -0.75};
  env->SetPhysicsState(qpos, qvel);
  std::vector<float> obs(20);
  env->WriteObservation(env::AsBytes(obs));
  for (int i = 0; i < 8; ++i) EXPECT_EQ(obs[i], static_cast<float>(qpos[i + 1])) << i;
  for (int i = 0; i < 9; ++i) EXPECT_EQ(obs[8 + i], static_cast<float>(qvel[i])) << i;
  // The torso frame sits at (0, 0, 0.7) moved by the slide joints; the hinge rooty turns it
  // about its own origin: xpos = (rootx, 0, 0.7 + rootz) = (0.3, 0, 0.9).
  EXPECT_FLOAT_EQ(obs[17], 0.3f);
  EXPECT_FLOAT_EQ(obs[18], 0.0f);
  EXPECT_FLOAT_EQ(obs[19], 0.9f);
}

TEST(HalfCheetah, FreeFallStepMatchesClosedFormAndTheTorsoPositionLagsOnePhysicsStep) {
  auto env = Make(CheetahTask::kDirection);
  FreeFall s;
  env->SetPhysicsState(s.qpos, s.qvel);
  std::vector<float> obs(20);
  const std::vector<float> zero(6, 0.0f);
  const auto r = env->Step(env::Action::Continuous(zero), env::AsBytes(obs));
  const double g = 9.81, h = 0.01;
  const auto q = env->qpos();
  const auto v = env->qvel();
  EXPECT_NEAR(q[1], 5.0 - g * h * h * 15, 1e-9);  // 1+2+3+4+5 = 15: 5 - 0.014715
  EXPECT_NEAR(v[1], -g * h * 5, 1e-9);            // -0.4905
  EXPECT_NEAR(q[0], 0.0, 1e-12);
  EXPECT_NEAR(obs[0], 5.0 - g * h * h * 15, 1e-6);  // obs[0] = qpos[1]
  EXPECT_NEAR(obs[9], -g * h * 5, 1e-6);            // obs[9] = qvel[1]
  // gym's get_body_com reads data.xpos after mj_step: the kinematics of the state before the
  // 5th physics step, z = 0.7 + 5 - g h^2 (1+2+3+4) = 5.69019.
  EXPECT_NEAR(obs[19], 0.7 + 5.0 - g * h * h * 10, 1e-6);
  // Direction task, no horizontal motion, no control: reward = 1 * 0 - 0.
  EXPECT_NEAR(r.reward, 0.0, 1e-9);
  EXPECT_FALSE(r.terminated);
  EXPECT_FALSE(r.truncated);
}

TEST(HalfCheetah, RewardIsDirectionTimesVelocityMinusControlCost) {
  // In the air with a forward speed of 1.5 m/s and no horizontal force, x advances 1.5 * 0.05
  // per action: v = 1.5 exactly (up to rounding).
  for (double d : {1.0, -1.0}) {
    CheetahOptions o;
    o.direction = d;
    auto env = Make(CheetahTask::kDirection, o);
    FreeFall s;
    s.qvel[0] = 1.5;
    env->SetPhysicsState(s.qpos, s.qvel);
    std::vector<float> obs(20);
    const std::vector<float> zero(6, 0.0f);
    const auto r = env->Step(env::Action::Continuous(zero), env::AsBytes(obs));
    EXPECT_NEAR(env->forward_velocity(), 1.5, 1e-9);
    EXPECT_NEAR(r.reward, d * 1.5, 1e-9);
  }
  // With controls: the reward is d * (x_after - x_before) / 0.05 - 0.05 ||clip(a)||^2, the
  // clipped a = (1, -1, 0.5, 0, 0.2, -0.3) (2 and -3 clip to 1 and -1):
  // ||a||^2 = 1 + 1 + 0.25 + 0 + 0.04 + 0.09 = 2.38, cost 0.119.
  auto env = Make(CheetahTask::kDirection);
  FreeFall s;
  env->SetPhysicsState(s.qpos, s.qvel);
  std::vector<float> obs(20);
  const std::vector<float> action = {2.0f, -3.0f, 0.5f, 0.0f, 0.2f, -0.3f};
  const double x_before = env->qpos()[0];
  const auto r = env->Step(env::Action::Continuous(action), env::AsBytes(obs));
  const double v = (env->qpos()[0] - x_before) / 0.05;
  const double cost =
      0.05 * (1.0 + 1.0 + 0.25 + 0.0 + double(0.2f) * double(0.2f) + double(0.3f) * double(0.3f));
  EXPECT_NEAR(env->control_cost(), 0.119, 1e-7);
  EXPECT_NEAR(r.reward, v - cost, 1e-12);
  EXPECT_NE(v, 0.0);  // the legs' torques move the torso
}

TEST(HalfCheetah, VelocityRewardIsMinusAbsoluteErrorMinusControlCost) {
  CheetahOptions o;
  o.velocity = 1.0;
  auto env = Make(CheetahTask::kVelocity, o);
  FreeFall s;
  s.qvel[0] = 1.5;
  env->SetPhysicsState(s.qpos, s.qvel);
  std::vector<float> obs(20);
  const std::vector<float> action = {0.5f, 0, 0, 0, 0, 0};
  const double x_before = env->qpos()[0];
  const auto r = env->Step(env::Action::Continuous(action), env::AsBytes(obs));
  const double v = (env->qpos()[0] - x_before) / 0.05;
  EXPECT_NEAR(r.reward, -std::abs(v - 1.0) - 0.05 * 0.25, 1e-12);
  EXPECT_GT(v, 0.0);
}

TEST(HalfCheetah, EpisodesAreTruncatedAt200StepsAndNeverTerminated) {
  auto env = Make(CheetahTask::kVelocity);
  std::vector<float> obs(20);
  env->Reset(3, env::AsBytes(obs));
  const std::vector<float> action = {1, -1, 1, -1, 1, -1};
  for (int t = 1; t <= 200; ++t) {
    const auto r = env->Step(env::Action::Continuous(action), env::AsBytes(obs));
    EXPECT_FALSE(r.terminated);
    EXPECT_EQ(r.truncated, t == 200) << t;
  }
  EXPECT_THROW(env->Step(env::Action::Continuous(action), env::AsBytes(obs)), UsageError);
}

TEST(HalfCheetah, ResetNoiseIsBoundedAndComesFromTheSeed) {
  auto env = Make(CheetahTask::kDirection);
  std::vector<float> a(20), b(20);
  env->Reset(11, env::AsBytes(a));
  for (double q : env->qpos()) {
    EXPECT_GE(q, -0.1);
    EXPECT_LE(q, 0.1);
  }
  // Torso frame after the forward pass: (qpos0, 0, 0.7 + qpos1).
  EXPECT_FLOAT_EQ(a[17], static_cast<float>(env->qpos()[0]));
  EXPECT_FLOAT_EQ(a[19], static_cast<float>(0.7 + env->qpos()[1]));
  env->Reset(11, env::AsBytes(b));
  EXPECT_EQ(a, b);
  env->Reset(12, env::AsBytes(b));
  EXPECT_NE(a, b);
}

TEST(HalfCheetah, PearlTaskSetsReproduceOysterBitForBit) {
  CheetahOptions o;
  const auto vel = PearlCheetahTasks(CheetahTask::kVelocity, o);
  ASSERT_EQ(vel.size(), 130u);
  // np.random.seed(1337); np.random.uniform(0.0, 3.0, size=(130,)) (numpy 1.24):
  EXPECT_EQ(vel[0], 0.7860740250467451);
  EXPECT_EQ(vel[1], 0.47605191646339684);
  EXPECT_EQ(vel[99], 0.3762089882646701);  // the last training task
  EXPECT_EQ(vel[100], 2.050959316523306);  // the first test task
  EXPECT_EQ(vel[129], 0.5583223214918457);
  EXPECT_EQ(PearlCheetahTasks(CheetahTask::kDirection, o), (std::vector<double>{-1.0, 1.0}));
  o.task_set = "pearl";
  o.task_index = 100;
  EXPECT_EQ(Make(CheetahTask::kVelocity, o)->task_value(), 2.050959316523306);
}

TEST(HalfCheetah, CaviaTaskSamplingCoversBothDirectionsAndTheVelocityRange) {
  CheetahOptions o;
  Rng rng(5);
  int forwards = 0;
  for (int i = 0; i < 200; ++i) {
    const double d = SampleCaviaCheetahTask(CheetahTask::kDirection, o, rng);
    ASSERT_TRUE(d == 1.0 || d == -1.0);
    forwards += d > 0;
    const double v = SampleCaviaCheetahTask(CheetahTask::kVelocity, o, rng);
    ASSERT_GE(v, 0.0);
    ASSERT_LT(v, 2.0);
  }
  EXPECT_GT(forwards, 70);
  EXPECT_LT(forwards, 130);
}

TEST(HalfCheetah, BadConfigsAreConfigErrorsNamingTheKey) {
  auto expect_error = [](const std::string& name, const Json& config, const std::string& key) {
    try {
      env::MakeEnvironment(name, config);
      FAIL() << config.dump();
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  expect_error("cheetah-dir", {{"frame_skip", -5}}, "frame_skip");
  expect_error("cheetah-vel", {{"task_set", "maml"}}, "task_set");
  expect_error("cheetah-dir", {{"direction", 0.5}}, "direction");
  expect_error("cheetah-vel", {{"task_index", 3}}, "task_index");  // needs task_set pearl
  expect_error("cheetah-vel", {{"task_set", "pearl"}, {"task_index", 130}}, "task_index");
  expect_error("cheetah-dir", {{"model_file", "/nonexistent/cheetah.xml"}}, "/nonexistent");
}

TEST(HalfCheetahModel, IsFoundThroughNeuromodConfigDirAndOtherModelsAreRejected) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "neuromod_mujoco_model_test";
  fs::create_directories(dir / "assets");
  // A valid MJCF that is not a Half-Cheetah (one free body).
  {
    std::ofstream out(dir / "assets" / "half_cheetah.xml");
    out << "<mujoco><worldbody><body name='ball'><freejoint/>"
           "<geom type='sphere' size='0.1'/></body></worldbody></mujoco>";
  }
  ::setenv("NEUROMOD_CONFIG_DIR", dir.c_str(), 1);
  EXPECT_EQ(FindConfigFile("assets/half_cheetah.xml"),
            (dir / "assets" / "half_cheetah.xml").string());
  try {
    Make(CheetahTask::kDirection);
    FAIL() << "a non-cheetah model was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("is not a Half-Cheetah model"), std::string::npos)
        << e.what();
  }
  ::unsetenv("NEUROMOD_CONFIG_DIR");
  fs::remove_all(dir);
  // Without the variable the source tree's configs/ is used.
  EXPECT_NE(FindConfigFile("assets/half_cheetah.xml").find("configs/assets/half_cheetah.xml"),
            std::string::npos);
  EXPECT_THROW(FindConfigFile("assets/no_such_model.xml"), ConfigError);
}

TEST(HalfCheetah, RendersAStickFigure) {
  auto env = Make(CheetahTask::kDirection);
  std::vector<float> obs(20);
  env->Reset(0, env::AsBytes(obs));
  const auto images = env->RenderImages();
  ASSERT_EQ(images.size(), 1u);
  const auto& img = images[0];
  ASSERT_EQ(img.rgb.size(), static_cast<size_t>(img.width) * img.height * 3);
  // The body colour (204, 153, 102) appears: the capsules were drawn.
  int body_pixels = 0;
  for (size_t p = 0; p + 2 < img.rgb.size(); p += 3) {
    body_pixels += img.rgb[p] == 204 && img.rgb[p + 1] == 153 && img.rgb[p + 2] == 102;
  }
  EXPECT_GT(body_pixels, 500);
}

}  // namespace half_cheetah_test
}  // namespace
}  // namespace neuromod::envs::mujoco
