#include "neuromod/envs/mujoco/half_cheetah_model.h"

#include <mujoco/mujoco.h>

#include <map>
#include <mutex>

#include "neuromod/core/error.h"

namespace neuromod::envs::mujoco {
namespace {
using internal::Concat;

const char* JointTypeName(int type) {
  switch (type) {
    case mjJNT_SLIDE:
      return "slide";
    case mjJNT_HINGE:
      return "hinge";
    case mjJNT_BALL:
      return "ball";
    default:
      return "free";
  }
}

std::string Name(const mjModel* m, int type, int id) {
  const char* name = mj_id2name(m, type, id);
  return name ? name : "";
}

// Throws unless `m` has the layout the environments index into.
void CheckStructure(const mjModel* m, const std::string& path) {
  auto fail = [&](const std::string& what) {
    throw ConfigError(Concat("model file '", path, "' is not a Half-Cheetah model: ", what));
  };
  if (m->nq != HalfCheetahModel::kNumQpos || m->nv != HalfCheetahModel::kNumQvel ||
      m->njnt != HalfCheetahModel::kNumQpos) {
    fail(Concat("expected 9 one-dimensional joints, found ", m->njnt, " joints with nq ", m->nq));
  }
  if (m->nu != HalfCheetahModel::kNumActuators) {
    fail(Concat("expected 6 actuators, found ", m->nu));
  }
  if (Name(m, mjOBJ_JOINT, 0) != "rootx" || m->jnt_type[0] != mjJNT_SLIDE) {
    fail("the first joint must be the slide joint 'rootx' (forward position)");
  }
  if (mj_name2id(m, mjOBJ_BODY, "torso") < 0) fail("no body named 'torso'");
}

std::mutex& CacheMutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace

std::shared_ptr<const HalfCheetahModel> HalfCheetahModel::Load(const std::string& path) {
  static auto* cache = new std::map<std::string, std::weak_ptr<const HalfCheetahModel>>;
  std::lock_guard<std::mutex> lock(CacheMutex());
  if (auto it = cache->find(path); it != cache->end()) {
    if (auto shared = it->second.lock()) return shared;
  }
  char error[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  if (m == nullptr) {
    throw ConfigError(Concat("model file '", path, "' does not load: ", error));
  }
  std::shared_ptr<const HalfCheetahModel> model(new HalfCheetahModel(m, path));
  CheckStructure(m, path);
  (*cache)[path] = model;
  return model;
}

HalfCheetahModel::HalfCheetahModel(mjModel_* model, std::string path)
    : model_(model), path_(std::move(path)) {
  torso_body_ = mj_name2id(model_, mjOBJ_BODY, "torso");
}

HalfCheetahModel::~HalfCheetahModel() { mj_deleteModel(model_); }

double HalfCheetahModel::timestep() const { return model_->opt.timestep; }

double HalfCheetahModel::total_mass() const {
  double total = 0.0;
  for (int b = 0; b < model_->nbody; ++b) total += model_->body_mass[b];
  return total;
}

std::vector<JointInfo> HalfCheetahModel::Joints() const {
  std::vector<JointInfo> joints;
  for (int j = 0; j < model_->njnt; ++j) {
    JointInfo info;
    info.name = Name(model_, mjOBJ_JOINT, j);
    info.type = JointTypeName(model_->jnt_type[j]);
    info.limited = model_->jnt_limited[j] != 0;
    info.range_low = model_->jnt_range[2 * j];
    info.range_high = model_->jnt_range[2 * j + 1];
    info.stiffness = model_->jnt_stiffness[j];
    const int dof = model_->jnt_dofadr[j];
    info.damping = model_->dof_damping[dof];
    info.armature = model_->dof_armature[dof];
    joints.push_back(info);
  }
  return joints;
}

std::vector<ActuatorInfo> HalfCheetahModel::Actuators() const {
  std::vector<ActuatorInfo> actuators;
  for (int a = 0; a < model_->nu; ++a) {
    ActuatorInfo info;
    info.name = Name(model_, mjOBJ_ACTUATOR, a);
    info.joint = Name(model_, mjOBJ_JOINT, model_->actuator_trnid[2 * a]);
    info.gear = model_->actuator_gear[6 * a];
    info.ctrl_low = model_->actuator_ctrlrange[2 * a];
    info.ctrl_high = model_->actuator_ctrlrange[2 * a + 1];
    actuators.push_back(info);
  }
  return actuators;
}

}  // namespace neuromod::envs::mujoco
