#include "neuromod/envs/mujoco/half_cheetah.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "neuromod/core/error.h"
#include "neuromod/core/random/numpy_random_state.h"
#include "neuromod/env/registry.h"
#include "neuromod/envs/mujoco/model_file.h"

namespace neuromod::envs::mujoco {
namespace {
using internal::Concat;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr const char* kDefaultModel = "assets/half_cheetah.xml";

void AddCommonKeys(Schema<CheetahOptions>& s) {
  s.Add("model_file", &CheetahOptions::model_file,
        "MJCF model path (empty: assets/half_cheetah.xml in the config directory)")
      .Add("frame_skip", &CheetahOptions::frame_skip,
           "physics steps of 0.01 s per action (reference 5)", InRange<int64_t>(1, 1000))
      .Add("reset_noise", &CheetahOptions::reset_noise,
           "reset: qpos += U(-x, x), qvel += x N(0, 1) (reference 0.1)", InRange(0.0, 10.0))
      .Add("ctrl_cost_weight", &CheetahOptions::ctrl_cost_weight,
           "control cost weight w in w ||a||^2 (reference 0.05)", InRange(0.0, 1e6))
      .Add("max_episode_steps", &CheetahOptions::max_episode_steps,
           "time limit (truncation; reference 200)", InRange<int64_t>(1, 1000000000))
      .Add("task_set", &CheetahOptions::task_set,
           "task distribution: cavia (sampled) or pearl (oyster's fixed list)",
           OneOf({"cavia", "pearl"}))
      .Add("task_index", &CheetahOptions::task_index,
           "-1: the task given directly; i >= 0: task i of the pearl task set",
           InRange<int64_t>(-1, 1000000));
}

void ValidateTaskIndex(CheetahTask task, const CheetahOptions& o, const std::string& prefix) {
  if (o.task_index < 0) return;
  if (o.task_set != "pearl") {
    throw ConfigError(Concat("config key '", prefix, "task_index': ", o.task_index,
                             " selects a task of a fixed task set, which needs task_set 'pearl' "
                             "(task_set is '",
                             o.task_set, "')"));
  }
  const int64_t n = task == CheetahTask::kDirection ? 2 : o.pearl_num_tasks;
  if (o.task_index >= n) {
    throw ConfigError(Concat("config key '", prefix, "task_index': ", o.task_index,
                             " is out of range; the pearl task set has ", n, " tasks (0..", n - 1,
                             ")"));
  }
}

std::string ResolveModelFile(const CheetahOptions& o) {
  return o.model_file.empty() ? FindConfigFile(kDefaultModel) : o.model_file;
}

}  // namespace

const Schema<CheetahOptions>& CheetahDirSchema() {
  static const auto* schema = [] {
    auto* s = new Schema<CheetahOptions>;
    AddCommonKeys(*s);
    s->Add("direction", &CheetahOptions::direction, "the task: +1 forwards, -1 backwards")
        .Validate([](const CheetahOptions& o, const std::string& prefix) {
          if (o.direction != 1.0 && o.direction != -1.0) {
            throw ConfigError(Concat("config key '", prefix, "direction': ", o.direction,
                                     " is not allowed; expected 1 or -1"));
          }
          ValidateTaskIndex(CheetahTask::kDirection, o, prefix);
        });
    return s;
  }();
  return *schema;
}

const Schema<CheetahOptions>& CheetahVelSchema() {
  static const auto* schema = [] {
    auto* s = new Schema<CheetahOptions>;
    AddCommonKeys(*s);
    s->Add("velocity", &CheetahOptions::velocity, "the task: target forward velocity (m/s)",
           InRange(-100.0, 100.0))
        .Add("velocity_low", &CheetahOptions::velocity_low,
             "cavia task set: lowest target velocity (reference 0)", InRange(-100.0, 100.0))
        .Add("velocity_high", &CheetahOptions::velocity_high,
             "cavia task set: highest target velocity (reference 2)", InRange(-100.0, 100.0))
        .Add("pearl_num_tasks", &CheetahOptions::pearl_num_tasks,
             "pearl task set: number of target velocities (reference 130)",
             InRange<int64_t>(1, 1000000))
        .Add("pearl_num_train_tasks", &CheetahOptions::pearl_num_train_tasks,
             "pearl task set: the first this many are training tasks (reference 100)",
             InRange<int64_t>(0, 1000000))
        .Add("pearl_task_seed", &CheetahOptions::pearl_task_seed,
             "pearl task set: numpy seed of the targets (reference 1337)",
             InRange<int64_t>(0, 4294967295))
        .Add("pearl_velocity_high", &CheetahOptions::pearl_velocity_high,
             "pearl task set: targets are U[0, this] (reference 3)", InRange(0.0, 100.0))
        .Validate([](const CheetahOptions& o, const std::string& prefix) {
          if (o.velocity_low > o.velocity_high) {
            throw ConfigError(Concat("config key '", prefix, "velocity_low': ", o.velocity_low,
                                     " is above velocity_high ", o.velocity_high));
          }
          if (o.pearl_num_train_tasks > o.pearl_num_tasks) {
            throw ConfigError(Concat("config key '", prefix,
                                     "pearl_num_train_tasks': ", o.pearl_num_train_tasks,
                                     " is above pearl_num_tasks ", o.pearl_num_tasks));
          }
          ValidateTaskIndex(CheetahTask::kVelocity, o, prefix);
        });
    return s;
  }();
  return *schema;
}

std::vector<double> PearlCheetahTasks(CheetahTask task, const CheetahOptions& options) {
  if (task == CheetahTask::kDirection) return {-1.0, 1.0};
  // np.random.seed(1337); np.random.uniform(0.0, 3.0, size=(130,)): low + range * random_sample.
  NumpyRandomState numpy(static_cast<uint32_t>(options.pearl_task_seed));
  std::vector<double> targets(static_cast<size_t>(options.pearl_num_tasks));
  for (auto& v : targets) v = 0.0 + options.pearl_velocity_high * numpy.RandomSample();
  return targets;
}

double SampleCaviaCheetahTask(CheetahTask task, const CheetahOptions& options, Rng& rng) {
  if (task == CheetahTask::kDirection) return rng.Bernoulli(0.5) ? 1.0 : -1.0;
  return rng.Uniform(options.velocity_low, options.velocity_high);
}

HalfCheetahEnv::HalfCheetahEnv(CheetahTask task, const CheetahOptions& options)
    : task_(task),
      options_(options),
      model_(HalfCheetahModel::Load(ResolveModelFile(options))),
      observation_space_(env::Space::Box({kObservationDim}, env::DType::kFloat32, -kInf, kInf)),
      action_space_(env::Space::Box({kActionDim}, env::DType::kFloat32, -1.0, 1.0)) {
  data_ = mj_makeData(model_->get());
  if (data_ == nullptr) throw RuntimeFailure("MuJoCo could not allocate the simulation data");
  dt_ = model_->timestep() * static_cast<double>(options_.frame_skip);
  if (options_.task_index >= 0) {
    task_value_ = PearlCheetahTasks(task_, options_)[static_cast<size_t>(options_.task_index)];
  } else {
    task_value_ = task_ == CheetahTask::kDirection ? options_.direction : options_.velocity;
  }
}

HalfCheetahEnv::~HalfCheetahEnv() { mj_deleteData(data_); }

std::string_view HalfCheetahEnv::name() const {
  return task_ == CheetahTask::kDirection ? "cheetah-dir" : "cheetah-vel";
}

void HalfCheetahEnv::SetTask(double value) {
  if (!std::isfinite(value) || (task_ == CheetahTask::kDirection && std::abs(value) != 1.0)) {
    throw UsageError(Concat("environment '", name(), "': task ", value, " is not allowed",
                            task_ == CheetahTask::kDirection ? " (expected 1 or -1)" : ""));
  }
  task_value_ = value;
}

void HalfCheetahEnv::WriteObservation(std::span<std::byte> obs) const {
  if (obs.size() != observation_space_.bytes()) {
    throw UsageError(Concat("environment '", name(), "': observation buffer has ", obs.size(),
                            " bytes; expected ", observation_space_.bytes()));
  }
  float* out = reinterpret_cast<float*>(obs.data());
  for (int i = 1; i < HalfCheetahModel::kNumQpos; ++i) *out++ = static_cast<float>(data_->qpos[i]);
  for (int i = 0; i < HalfCheetahModel::kNumQvel; ++i) *out++ = static_cast<float>(data_->qvel[i]);
  const mjtNum* torso = data_->xpos + 3 * model_->torso_body();
  for (int i = 0; i < 3; ++i) *out++ = static_cast<float>(torso[i]);
}

void HalfCheetahEnv::Reset(uint64_t seed, std::span<std::byte> obs) {
  rng_.Seed(seed);
  Reset(obs);
}

void HalfCheetahEnv::Reset(std::span<std::byte> obs) {
  const mjModel* m = model_->get();
  mj_resetData(m, data_);
  const double noise = options_.reset_noise;
  for (int i = 0; i < m->nq; ++i) data_->qpos[i] = m->qpos0[i] + rng_.Uniform(-noise, noise);
  for (int i = 0; i < m->nv; ++i) data_->qvel[i] = noise * rng_.Normal();
  mj_forward(m, data_);
  steps_ = 0;
  forward_velocity_ = 0.0;
  control_cost_ = 0.0;
  episode_over_ = false;
  WriteObservation(obs);
}

env::StepResult HalfCheetahEnv::Step(const env::Action& action, std::span<std::byte> obs) {
  if (episode_over_) {
    throw UsageError(Concat("environment '", name(), "': the episode has ended; call Reset first"));
  }
  ValidateAction(action);  // size and finiteness; out-of-range values are clipped here
  double squared = 0.0;
  for (int i = 0; i < kActionDim; ++i) {
    const double a = std::clamp(static_cast<double>(action.values[i]), -1.0, 1.0);
    data_->ctrl[i] = a;
    squared += a * a;
  }
  const mjModel* m = model_->get();
  const double x_before = data_->qpos[0];
  for (int64_t k = 0; k < options_.frame_skip; ++k) mj_step(m, data_);
  forward_velocity_ = (data_->qpos[0] - x_before) / dt_;
  control_cost_ = options_.ctrl_cost_weight * squared;
  env::StepResult r;
  r.reward = task_ == CheetahTask::kDirection
                 ? task_value_ * forward_velocity_ - control_cost_
                 : -std::abs(forward_velocity_ - task_value_) - control_cost_;
  ++steps_;
  r.truncated = steps_ >= options_.max_episode_steps;
  episode_over_ = r.truncated;
  WriteObservation(obs);
  return r;
}

void HalfCheetahEnv::SetPhysicsState(std::span<const double> qpos, std::span<const double> qvel) {
  if (qpos.size() != HalfCheetahModel::kNumQpos || qvel.size() != HalfCheetahModel::kNumQvel) {
    throw UsageError(Concat("environment '", name(),
                            "': a state has 9 qpos and 9 qvel values; got ", qpos.size(), " and ",
                            qvel.size()));
  }
  std::copy(qpos.begin(), qpos.end(), data_->qpos);
  std::copy(qvel.begin(), qvel.end(), data_->qvel);
  mj_forward(model_->get(), data_);
  episode_over_ = false;
}

std::array<double, 9> HalfCheetahEnv::qpos() const {
  std::array<double, 9> q;
  std::copy(data_->qpos, data_->qpos + 9, q.begin());
  return q;
}

std::array<double, 9> HalfCheetahEnv::qvel() const {
  std::array<double, 9> q;
  std::copy(data_->qvel, data_->qvel + 9, q.begin());
  return q;
}

nlohmann::json HalfCheetahEnv::Describe() const {
  nlohmann::json j = {{"task", task_ == CheetahTask::kDirection ? "direction" : "velocity"},
                      {"task_value", task_value_},
                      {"task_set", options_.task_set},
                      {"model_file", model_->path()},
                      {"frame_skip", options_.frame_skip},
                      {"dt", dt_},
                      {"total_mass", model_->total_mass()},
                      {"qpos", qpos()},
                      {"qvel", qvel()}};
  if (options_.task_set == "pearl") {
    j["num_tasks"] = task_ == CheetahTask::kDirection ? 2 : options_.pearl_num_tasks;
    j["num_train_tasks"] = task_ == CheetahTask::kDirection ? 2 : options_.pearl_num_train_tasks;
  }
  return j;
}

std::vector<env::LabelledObservation> HalfCheetahEnv::DistinctObservations() const {
  // Not enumerable; the current state stands for it (so that --render draws it).
  env::LabelledObservation o;
  o.label = "current state";
  o.values.resize(kObservationDim);
  WriteObservation(std::as_writable_bytes(std::span<float>(o.values)));
  return {o};
}

nlohmann::json HalfCheetahEnv::GetState() const {
  const mjModel* m = model_->get();
  uint64_t words[4];
  std::memcpy(words, &rng_, sizeof(words));
  const mjtNum* torso = data_->xpos + 3 * model_->torso_body();
  return {
      {"qpos", std::vector<double>(data_->qpos, data_->qpos + m->nq)},
      {"qvel", std::vector<double>(data_->qvel, data_->qvel + m->nv)},
      // The solver starts from the last accelerations: needed for a bit-identical resume.
      {"qacc_warmstart", std::vector<double>(data_->qacc_warmstart, data_->qacc_warmstart + m->nv)},
      {"time", data_->time},
      {"torso_xpos", std::vector<double>(torso, torso + 3)},
      {"task_value", task_value_},
      {"forward_velocity", forward_velocity_},
      {"control_cost", control_cost_},
      {"steps", steps_},
      {"episode_over", episode_over_},
      {"rng", std::vector<uint64_t>(words, words + 4)}};
}

void HalfCheetahEnv::SetState(const nlohmann::json& state) {
  try {
    const auto qpos = state.at("qpos").get<std::vector<double>>();
    const auto qvel = state.at("qvel").get<std::vector<double>>();
    const auto warm = state.at("qacc_warmstart").get<std::vector<double>>();
    const auto torso = state.at("torso_xpos").get<std::vector<double>>();
    const auto words = state.at("rng").get<std::vector<uint64_t>>();
    const auto steps = state.at("steps").get<int64_t>();
    if (qpos.size() != 9 || qvel.size() != 9 || warm.size() != 9 || torso.size() != 3 ||
        words.size() != 4 || steps < 0 || steps > options_.max_episode_steps) {
      throw UsageError("inconsistent values");
    }
    for (const auto* v : {&qpos, &qvel, &warm, &torso}) {
      for (double x : *v) {
        if (!std::isfinite(x))
          throw UsageError("qpos, qvel, qacc_warmstart and torso_xpos must be finite");
      }
    }
    SetTask(state.at("task_value").get<double>());
    const mjModel* m = model_->get();
    mj_resetData(m, data_);
    std::copy(qpos.begin(), qpos.end(), data_->qpos);
    std::copy(qvel.begin(), qvel.end(), data_->qvel);
    mj_forward(m, data_);
    std::copy(warm.begin(), warm.end(), data_->qacc_warmstart);
    std::copy(torso.begin(), torso.end(), data_->xpos + 3 * model_->torso_body());
    data_->time = state.at("time").get<double>();
    forward_velocity_ = state.at("forward_velocity").get<double>();
    control_cost_ = state.at("control_cost").get<double>();
    steps_ = steps;
    episode_over_ = state.at("episode_over").get<bool>();
    std::memcpy(static_cast<void*>(&rng_), words.data(), sizeof(words[0]) * 4);
  } catch (const std::exception& e) {
    throw UsageError(Concat("environment '", name(), "': invalid state: ", e.what()));
  }
}

namespace {
template <CheetahTask kTask>
struct CheetahEnvOf : HalfCheetahEnv {
  explicit CheetahEnvOf(const CheetahOptions& o) : HalfCheetahEnv(kTask, o) {}
};

env::EnvironmentType MakeCheetahDirType() {
  return env::MakeEnvironmentType<CheetahOptions, CheetahEnvOf<CheetahTask::kDirection>>(
      "cheetah-dir",
      "MuJoCo Half-Cheetah running forwards or backwards (CAVIA/PEARL meta-RL; thesis Ch. 4)",
      "continuous", CheetahDirSchema(),
      {{"--direction", "direction", "the task: 1 forwards, -1 backwards"},
       {"--task-set", "task_set", "cavia or pearl"},
       {"--task-index", "task_index", "task i of the pearl task set"}});
}

env::EnvironmentType MakeCheetahVelType() {
  return env::MakeEnvironmentType<CheetahOptions, CheetahEnvOf<CheetahTask::kVelocity>>(
      "cheetah-vel",
      "MuJoCo Half-Cheetah running at a target velocity (CAVIA/PEARL meta-RL; thesis Ch. 4)",
      "continuous", CheetahVelSchema(),
      {{"--velocity", "velocity", "the task: target forward velocity"},
       {"--task-set", "task_set", "cavia or pearl"},
       {"--task-index", "task_index", "task i of the pearl task set"}});
}
}  // namespace

NEUROMOD_REGISTER_ENVIRONMENT(MakeCheetahDirType());
NEUROMOD_REGISTER_ENVIRONMENT(MakeCheetahVelType());

}  // namespace neuromod::envs::mujoco
