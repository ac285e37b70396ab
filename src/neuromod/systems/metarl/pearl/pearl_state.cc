// Checkpointing of PEARL's learner and algorithm state (pearl_learner.h, pearl_algorithm.h): the
// networks, the Adam moments, both generators, the replay and encoder buffers and the counters,
// so that a run restored from them continues bit for bit.

#include <cstring>
#include <fstream>
#include <type_traits>

#include "neuromod/core/error.h"
#include "neuromod/nn/checked_load.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/systems/metarl/pearl/pearl_algorithm.h"
#include "neuromod/systems/metarl/pearl/pearl_learner.h"

namespace neuromod::metarl {
namespace {

static_assert(std::is_trivially_copyable_v<Rng> && sizeof(Rng) == 4 * sizeof(uint64_t),
              "Rng is checkpointed as its four state words");

template <class Saveable>
void WriteSub(torch::serialize::OutputArchive& archive, const char* key, const Saveable& item) {
  torch::serialize::OutputArchive sub;
  item.save(sub);
  archive.write(key, sub);
}

template <class Loadable>
void ReadSub(torch::serialize::InputArchive& archive, const char* key, Loadable& item,
             const std::string& path) {
  torch::serialize::InputArchive sub;
  archive.read(key, sub);
  if constexpr (std::is_base_of_v<torch::nn::Module, Loadable>) {
    // Networks: every tensor's shape checked (a checkpoint of other sizes is refused by name).
    nn::LoadModuleChecked(item, sub, "PEARL checkpoint '" + path + "' " + key);
  } else {
    item.load(sub);
  }
}

}  // namespace

void PearlLearner::Save(const std::string& path) {
  SyncToTorch();
  torch::serialize::OutputArchive archive;
  WriteSub(archive, "encoder", *encoder_);
  WriteSub(archive, "qf1", *qf1_);
  WriteSub(archive, "qf2", *qf2_);
  WriteSub(archive, "vf", *vf_);
  WriteSub(archive, "target_vf", *target_vf_);
  WriteSub(archive, "policy", *policy_);
  WriteSub(archive, "policy_opt", *policy_opt_);
  WriteSub(archive, "qf1_opt", *qf1_opt_);
  WriteSub(archive, "qf2_opt", *qf2_opt_);
  WriteSub(archive, "vf_opt", *vf_opt_);
  WriteSub(archive, "context_opt", *context_opt_);
  archive.write("generator", generator_.get_state(), /*is_buffer=*/true);
  archive.save_to(path);
}

void PearlLearner::Load(const std::string& path) {
  // The file replaces the modules; the fast step's copy is re-read before its next step.
  torch_stale_ = false;
  fast_stale_ = true;
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path, device_);
    ReadSub(archive, "encoder", *encoder_, path);
    ReadSub(archive, "qf1", *qf1_, path);
    ReadSub(archive, "qf2", *qf2_, path);
    ReadSub(archive, "vf", *vf_, path);
    ReadSub(archive, "target_vf", *target_vf_, path);
    ReadSub(archive, "policy", *policy_, path);
    ReadSub(archive, "policy_opt", *policy_opt_, path);
    ReadSub(archive, "qf1_opt", *qf1_opt_, path);
    ReadSub(archive, "qf2_opt", *qf2_opt_, path);
    ReadSub(archive, "vf_opt", *vf_opt_, path);
    ReadSub(archive, "context_opt", *context_opt_, path);
    torch::Tensor state;
    archive.read("generator", state, /*is_buffer=*/true);
    generator_.set_state(state.to(torch::kCPU));
  } catch (const c10::Error& e) {
    throw RuntimeFailure(internal::Concat(
        "PEARL checkpoint '", path, "' does not fit these networks: ", e.what_without_backtrace()));
  }
}

bool PearlLearner::ParametersFinite() {
  SyncToTorch();
  for (const NetSlot& slot : NetSlots()) {
    for (const auto& p : slot.module->parameters()) {
      if (!torch::isfinite(p).all().item<bool>()) return false;
    }
  }
  return true;
}

Json PearlAlgorithm::CounterState() const {
  uint64_t words[4];
  std::memcpy(words, static_cast<const void*>(&rng_), sizeof(words));
  return {{"iteration", iteration_},
          {"total_env_steps", total_env_steps_},
          {"env_counter", env_counter_},
          {"rng", {words[0], words[1], words[2], words[3]}}};
}

void PearlAlgorithm::RestoreCounters(int64_t iteration, int64_t total_env_steps,
                                     uint64_t env_counter, const std::array<uint64_t, 4>& rng) {
  iteration_ = iteration;
  total_env_steps_ = total_env_steps;
  env_counter_ = env_counter;
  std::memcpy(static_cast<void*>(&rng_), rng.data(), sizeof(uint64_t) * 4);
}

void PearlAlgorithm::SaveBuffers(const std::string& path) const {
  std::ofstream out(path, std::ios::binary);
  for (const auto& b : replay_) b.Save(out);
  for (const auto& b : encoder_) b.Save(out);
  out.flush();
  if (!out) throw RuntimeFailure("cannot write the PEARL buffers to '" + path + "'");
}

void PearlAlgorithm::LoadBuffers(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RuntimeFailure("cannot read the PEARL buffers '" + path + "'");
  try {
    for (auto& b : replay_) b.Load(in);
    for (auto& b : encoder_) b.Load(in);
  } catch (const RuntimeFailure& e) {
    throw RuntimeFailure("PEARL buffers '" + path + "': " + e.what());
  }
}

}  // namespace neuromod::metarl
