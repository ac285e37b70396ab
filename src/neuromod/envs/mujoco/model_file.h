// Where the physics environments find their MJCF model files at run time.
//
// The Half-Cheetah model (thesis Ch. 4, §4.6) is a project file, `configs/assets/
// half_cheetah.xml`, installed with the configs. It is found the way the CLI finds configs:
// `$NEUROMOD_CONFIG_DIR`, else the source tree's `configs/` (a build used in place), else the
// installed `share/neuromod/configs/`.
#ifndef NEUROMOD_ENVS_MUJOCO_MODEL_FILE_H_
#define NEUROMOD_ENVS_MUJOCO_MODEL_FILE_H_

#include <string>

namespace neuromod::envs::mujoco {

// The path of `relative` (e.g. "assets/half_cheetah.xml") under the config directory; throws
// ConfigError naming every place looked in if it is in none of them.
std::string FindConfigFile(const std::string& relative);

}  // namespace neuromod::envs::mujoco

#endif  // NEUROMOD_ENVS_MUJOCO_MODEL_FILE_H_
