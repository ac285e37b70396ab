// Half-Cheetah meta-RL tasks: `cheetah-dir` (run forwards or backwards) and `cheetah-vel` (run at
// a target velocity), thesis Ch. 4, §4.6 "Half-Cheetah" (Figs. 4.2b-c CAVIA, 4.3b-c PEARL).
//
// The semantics are CAVIA's `rl/envs/mujoco/half_cheetah.py` (lmzintgraf/cavia 91f093a,
// byte-identical in dlpbc/nm-metarl e90252a) on gym 0.10.5's HalfCheetahEnv:
//   - one action = `frame_skip` (5) physics steps of 0.01 s with the 6 motor controls held;
//     actions are clipped to [-1, 1] (the reference's action wrapper) and may arrive unclipped;
//   - reset: qpos = U(-0.1, 0.1) per coordinate, qvel = 0.1 N(0, 1), from the copy's own Rng;
//   - observation (20 floats) = qpos[1:] (8) ⊕ qvel (9) ⊕ the torso position (3). gym's
//     `get_body_com` returns the body *frame* position `xpos` (not the centre of mass), read
//     after `mj_step` without a new forward pass, i.e. from the kinematics at the start of the
//     last physics step (mujoco-py's `sim.step()` is `mj_step`): both quirks are reproduced;
//   - v = (x_after - x_before) / (frame_skip * 0.01) from qpos[0] (the torso x), control cost
//     0.05 ||a||^2; dir: r = d v - cost with d = ±1; vel: r = -|v - v*| - cost;
//   - truncated after 200 steps (gym TimeLimit); never terminated.
// Task sets (options `task_set`, `task_index`): "cavia" samples d = 2 Bernoulli(0.5) - 1 or
// v* ~ U[0, 2]; "pearl" is oyster's fixed list (katerakelly/oyster 44e20fd,
// `rlkit/envs/half_cheetah_vel.py`, `half_cheetah_dir.py`): cheetah-vel 130 targets
// U[0, 3] drawn with numpy's `np.random.seed(1337)` (reproduced bit for bit), tasks 0-99 for
// training and 100-129 for testing; cheetah-dir the two directions [-1, +1].
#ifndef NEUROMOD_ENVS_MUJOCO_HALF_CHEETAH_H_
#define NEUROMOD_ENVS_MUJOCO_HALF_CHEETAH_H_

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/core/rng.h"
#include "neuromod/env/environment.h"
#include "neuromod/envs/mujoco/half_cheetah_model.h"

struct mjData_;

namespace neuromod::envs::mujoco {

enum class CheetahTask { kDirection, kVelocity };

struct CheetahOptions {
  std::string model_file;  // empty: assets/half_cheetah.xml in the config directory
  int64_t frame_skip = 5;
  double reset_noise = 0.1;
  double ctrl_cost_weight = 0.05;
  int64_t max_episode_steps = 200;
  std::string task_set = "cavia";  // "cavia" or "pearl"
  int64_t task_index = -1;         // >= 0: task `task_index` of the pearl set overrides the task
  double direction = 1.0;          // cheetah-dir: the task (+1 forwards, -1 backwards)
  double velocity = 0.0;           // cheetah-vel: the task (target forward velocity)
  // CAVIA's task distribution of cheetah-vel: v* ~ U[velocity_low, velocity_high].
  double velocity_low = 0.0;
  double velocity_high = 2.0;
  // PEARL's cheetah-vel task set: pearl_num_tasks targets U[0, pearl_velocity_high] from numpy's
  // legacy RandomState(pearl_task_seed); the first pearl_num_train_tasks are the training tasks.
  int64_t pearl_num_tasks = 130;
  int64_t pearl_num_train_tasks = 100;
  int64_t pearl_task_seed = 1337;
  double pearl_velocity_high = 3.0;
};

const Schema<CheetahOptions>& CheetahDirSchema();
const Schema<CheetahOptions>& CheetahVelSchema();

// PEARL's task list for `task` (the direction or target velocity of task i).
std::vector<double> PearlCheetahTasks(CheetahTask task, const CheetahOptions& options);
// One task drawn from CAVIA's distribution (d = 2 Bernoulli(0.5) - 1, or v* ~ U[low, high]).
double SampleCaviaCheetahTask(CheetahTask task, const CheetahOptions& options, Rng& rng);

class HalfCheetahEnv : public env::Environment {
 public:
  static constexpr int kObservationDim = 20;
  static constexpr int kActionDim = 6;

  HalfCheetahEnv(CheetahTask task, const CheetahOptions& options);
  ~HalfCheetahEnv() override;
  HalfCheetahEnv(const HalfCheetahEnv&) = delete;
  HalfCheetahEnv& operator=(const HalfCheetahEnv&) = delete;

  std::string_view name() const override;
  const env::Space& observation_space() const override { return observation_space_; }
  const env::Space& action_space() const override { return action_space_; }
  std::optional<int64_t> max_episode_steps() const override { return options_.max_episode_steps; }

  void Reset(uint64_t seed, std::span<std::byte> obs) override;
  void Reset(std::span<std::byte> obs) override;
  env::StepResult Step(const env::Action& action, std::span<std::byte> obs) override;
  nlohmann::json Describe() const override;
  std::vector<env::LabelledObservation> DistinctObservations() const override;
  std::vector<env::RgbImage> RenderImages() const override;
  nlohmann::json GetState() const override;
  void SetState(const nlohmann::json& state) override;

  // The task: the direction (cheetah-dir) or the target velocity (cheetah-vel).
  void SetTask(double value);
  double task_value() const { return task_value_; }
  CheetahTask task() const { return task_; }
  const CheetahOptions& options() const { return options_; }
  const HalfCheetahModel& model() const { return *model_; }
  // Seconds per action (frame_skip physics steps).
  double dt() const { return dt_; }
  // The last step's forward velocity and control cost.
  double forward_velocity() const { return forward_velocity_; }
  double control_cost() const { return control_cost_; }

  // Scripted states for tests and tools: sets qpos (9) and qvel (9) and runs MuJoCo's forward
  // pass, as gym's `set_state` does; the next observation then reads the fresh kinematics.
  void SetPhysicsState(std::span<const double> qpos, std::span<const double> qvel);
  std::array<double, 9> qpos() const;
  std::array<double, 9> qvel() const;
  // Writes the current observation (20 floats) into `obs`.
  void WriteObservation(std::span<std::byte> obs) const;

 private:
  CheetahTask task_;
  CheetahOptions options_;
  std::shared_ptr<const HalfCheetahModel> model_;
  mjData_* data_ = nullptr;
  env::Space observation_space_;
  env::Space action_space_;
  Rng rng_;
  double dt_ = 0.0;
  double task_value_ = 0.0;
  double forward_velocity_ = 0.0;
  double control_cost_ = 0.0;
  int64_t steps_ = 0;
  bool episode_over_ = true;
};

}  // namespace neuromod::envs::mujoco

#endif  // NEUROMOD_ENVS_MUJOCO_HALF_CHEETAH_H_
