// The immutable Half-Cheetah physics model shared by every environment copy (thesis Ch. 4,
// §4.6; the gym 0.10.5 HalfCheetah model that CAVIA and PEARL run).
//
// MuJoCo separates the model (`mjModel`: bodies, joints, actuators, options; never changed by
// simulation) from the mutable simulation state (`mjData`). One model is compiled per MJCF file
// and shared, read-only, by all copies; each copy owns one `mjData` (see half_cheetah.h). The
// loader checks the structure the environments rely on (9 joints: rootx, rootz, rooty and six
// hinges; 6 motors) and reports the model's facts for the structure test and `--info`. MuJoCo
// types stay out of this header (forward declarations), so users need no MuJoCo headers.
#ifndef NEUROMOD_ENVS_MUJOCO_HALF_CHEETAH_MODEL_H_
#define NEUROMOD_ENVS_MUJOCO_HALF_CHEETAH_MODEL_H_

#include <memory>
#include <string>
#include <vector>

struct mjModel_;

namespace neuromod::envs::mujoco {

struct JointInfo {
  std::string name;
  std::string type;  // "slide" or "hinge"
  bool limited = false;
  double range_low = 0.0;
  double range_high = 0.0;
  double stiffness = 0.0;
  double damping = 0.0;
  double armature = 0.0;
};

struct ActuatorInfo {
  std::string name;
  std::string joint;
  double gear = 0.0;
  double ctrl_low = 0.0;
  double ctrl_high = 0.0;
};

class HalfCheetahModel {
 public:
  static constexpr int kNumQpos = 9;
  static constexpr int kNumQvel = 9;
  static constexpr int kNumActuators = 6;

  // Compiles the MJCF file at `path` once per path (later calls share the compiled model).
  // Throws ConfigError if the file does not load or lacks the Half-Cheetah structure.
  static std::shared_ptr<const HalfCheetahModel> Load(const std::string& path);

  ~HalfCheetahModel();
  HalfCheetahModel(const HalfCheetahModel&) = delete;
  HalfCheetahModel& operator=(const HalfCheetahModel&) = delete;

  const mjModel_* get() const { return model_; }
  const std::string& path() const { return path_; }
  int torso_body() const { return torso_body_; }
  double timestep() const;
  double total_mass() const;  // sum of the body masses (the compiler's settotalmass)
  std::vector<JointInfo> Joints() const;
  std::vector<ActuatorInfo> Actuators() const;

 private:
  HalfCheetahModel(mjModel_* model, std::string path);
  mjModel_* model_ = nullptr;
  std::string path_;
  int torso_body_ = -1;
};

}  // namespace neuromod::envs::mujoco

#endif  // NEUROMOD_ENVS_MUJOCO_HALF_CHEETAH_MODEL_H_
