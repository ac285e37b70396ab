// The feature extractors of PENN-A (thesis §3.4.1, §3.7.1, Tables 3.1 and 3.2; reference
// dlpbc/penn-a 1f11e03, `core/nn_feature_extractor.py`, `utils/minecraft/
// conv_nn_feature_extractor.py`, `utils/*/utils.py` TrainerFeatExtAE).
//
// FC autoencoder (CT-graph): 144 → 64 → 16 → 64 → 144, ReLU after every layer (the output layer
// too); the latent is the encoder's ReLU output (16). Trained with SGD (lr 0.001, momentum 0.9)
// on the mean squared error of inputs/255 — the thesis text says vanilla SGD, the code uses
// momentum 0.9 (docs/fidelity.md).
// Conv autoencoder (T-maze): encoder Conv 3→16→32→32→8, kernel 3, stride 2, no padding, ReLU
// (32 → 15 → 7 → 3 → 1: an 8-d latent); decoder ConvTranspose 8→32→32→16 (k3 s2) + ReLU and
// 16→3 (k4 s2) + sigmoid (1 → 3 → 7 → 15 → 32). Binary cross-entropy, RMSprop lr 5e-4 (PyTorch
// defaults α 0.99, ε 1e-8). Inputs are HWC images, transposed to CHW and scaled by 1/255.
// PyTorch's default initialisation (U(±1/√fan_in) for weights and biases) from the extractor's
// own generator.
//
// Training step: `batch` (32) distinct buffer slots; `batches_per_epoch` (128) × `epochs` (20)
// steps per generation. Observations are deterministic and few, so a batch holds few distinct
// observations: with `deduplicate_batches` (default) the forward/backward pass runs once per
// distinct observation with the loss weighted by its count — the same loss and gradient as the
// reference's full batch, up to float summation order. Both training steps are hand-differentiated
// by default (`fused`; equal to the autograd step to float rounding, tested): the fc one with BLAS
// GEMMs, the conv one in conv_autoencoder_step.h. LibTorch's per-op overhead, not arithmetic,
// dominated their 2,560 steps per generation.
#ifndef NEUROMOD_SYSTEMS_PENNA_AUTOENCODERS_H_
#define NEUROMOD_SYSTEMS_PENNA_AUTOENCODERS_H_

#include <ATen/core/Generator.h>
#include <torch/nn/module.h>
#include <torch/nn/modules/container/sequential.h>
#include <torch/optim/optimizer.h>

#include <memory>
#include <string>
#include <vector>

#include "neuromod/evolution/features.h"
#include "neuromod/systems/penna/conv_autoencoder_step.h"

namespace neuromod::systems::penna {

struct AutoencoderOptions {
  std::string kind = "fc";                         // "fc" (Table 3.1) or "conv" (Table 3.2)
  std::vector<int64_t> observation_shape{12, 12};  // fc: any shape (flattened); conv: H, W, 3
  double learning_rate = 0.001;                    // fc 0.001 (SGD); conv 0.0005 (RMSprop)
  double momentum = 0.9;                           // fc only
  int epochs = 20;
  int batches_per_epoch = 128;
  int batch_size = 32;
  bool deduplicate_batches = true;
  // A hand-differentiated forward/backward and SGD (fc) / RMSprop (conv) step over the same
  // parameters (GEMMs, no autograd graph); false runs LibTorch's autograd and optim::SGD /
  // optim::RMSprop, the reference the fused paths are tested against.
  bool fused = true;
};

class Autoencoder : public evolution::FeatureExtractor {
 public:
  Autoencoder(const AutoencoderOptions& options, uint64_t seed);
  ~Autoencoder() override;

  int latent_size() const override { return latent_size_; }
  void Encode(std::span<const uint8_t> observations, int n, std::span<float> latents) override;
  double Train(const evolution::ObservationBuffer& buffer, const PixelLookup& pixels,
               Rng& rng) override;
  void Save(std::ostream& out) const override;
  void Load(std::istream& in) override;

  // One optimisation step on `inputs` (n observations as floats in [0, 1], model layout) with
  // per-row weights summing to 1 over the batch's elements; returns the loss.
  double TrainStep(const torch::Tensor& inputs, const torch::Tensor& row_weights);
  // Reconstruction of inputs (model layout).
  torch::Tensor Reconstruct(const torch::Tensor& inputs);
  // uint8 observations → model input tensor (n, ...) in [0, 1].
  torch::Tensor ToInput(std::span<const uint8_t> observations, int n) const;
  // The fused fc step on `rows` observations as floats in [0, 1] (row-major, pixels each) with
  // loss weights per row; returns the loss. Used by Train when options().fused.
  double FusedStep(const float* inputs, const float* row_weights, int rows);
  // The fused conv step on `rows` observations as floats in [0, 1] in model layout (image-major
  // [row][3][32][32]) with loss weights per row; returns the loss. Used by Train when
  // options().fused.
  double FusedConvStep(const float* inputs, const float* row_weights, int rows);
  // The reconstruction loss the reference minimises, mean over the batch.
  torch::Tensor Loss(const torch::Tensor& reconstruction, const torch::Tensor& target) const;
  const AutoencoderOptions& options() const { return options_; }
  std::vector<torch::Tensor> parameters() const;

 private:
  AutoencoderOptions options_;
  int64_t pixels_ = 0;
  int latent_size_ = 0;
  torch::nn::Sequential encoder_{nullptr};
  torch::nn::Sequential decoder_{nullptr};
  std::unique_ptr<torch::optim::Optimizer> optimizer_;
  // Fused paths' optimiser state, one buffer per parameter: fc SGD momentum, conv RMSprop square
  // averages; and scratch (fc activations; conv parameter gradients).
  std::vector<torch::Tensor> momentum_;
  std::vector<float> scratch_;
  std::unique_ptr<ConvAutoencoderStep> conv_step_;
  // Raw parameter and momentum pointers with their sizes (Module::parameters() walks the module
  // tree and builds a dictionary; far too slow per step). Refreshed after Load.
  void CacheParameters();
  std::vector<float*> param_data_, momentum_data_;
  std::vector<int64_t> param_numel_;
};

}  // namespace neuromod::systems::penna

#endif  // NEUROMOD_SYSTEMS_PENNA_AUTOENCODERS_H_
