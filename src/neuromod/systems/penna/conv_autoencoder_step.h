// A hand-differentiated training step for PENN-A's convolutional autoencoder (thesis §3.6,
// Table 3.2; reference dlpbc/penn-a 1f11e03, `utils/minecraft/conv_nn_feature_extractor.py`):
// encoder Conv 3→16→32→32→8 (kernel 3, stride 2, no padding, ReLU; 32 → 15 → 7 → 3 → 1),
// decoder ConvTranspose 8→32→32→16 (k3 s2, ReLU) and 16→3 (k4 s2, sigmoid; 1 → 3 → 7 → 15 → 32),
// binary cross-entropy against the input, and PyTorch's RMSprop update (α 0.99, ε 1e-8, no
// momentum, not centred, no weight decay).
//
// Every layer is one GEMM over the whole batch: activations are stored channel-major
// [C][image][H][W], so a convolution is W[Cout × Cin·k·k] · im2col(x) and a transposed
// convolution is col2im(Wᵀ · x). Parameters stay in PyTorch's layout (Conv2d [Cout, Cin, k, k],
// ConvTranspose2d [Cin, Cout, k, k], biases [Cout]) so the step works on the LibTorch modules'
// own tensors. No LibTorch here; scratch grows to the largest batch seen and is reused.
#ifndef NEUROMOD_SYSTEMS_PENNA_CONV_AUTOENCODER_STEP_H_
#define NEUROMOD_SYSTEMS_PENNA_CONV_AUTOENCODER_STEP_H_

#include <array>
#include <cstdint>
#include <vector>

namespace neuromod::systems::penna {

class ConvAutoencoderStep {
 public:
  // 8 layers × (weight, bias), in module order: encoder then decoder.
  static constexpr int kParameters = 16;
  // Element count of parameter i.
  static int64_t ParameterSize(int i);

  // Loss L = Σ_r weights[r] Σ_pixels BCE(reconstruction, x) of `images` inputs x (image-major
  // [image][3][32][32], values in [0, 1]) and writes ∂L/∂θ into grads[i] (overwritten).
  // BCE and its gradient as PyTorch computes them: log terms clamped at −100, the gradient
  // (y − x)/max(y(1 − y), 1e−12) through the sigmoid's y(1 − y).
  double Gradient(const std::array<const float*, kParameters>& params, const float* x,
                  const float* weights, int images, const std::array<float*, kParameters>& grads);
  // Encoder output (the 8-d latent, after its ReLU) of `images` inputs, image-major [image][8].
  void Encode(const std::array<const float*, kParameters>& params, const float* x, int images,
              float* latents);

 private:
  void Forward(const std::array<const float*, kParameters>& params, const float* x, int images,
               int last_layer);
  void Reserve(int images);
  int capacity_ = 0;
  // Per layer: its input activation [Cin][n·Hin·Win] (layer 0's is the transposed input), its
  // output and the column buffer; gradients share one scratch of the largest size.
  std::vector<float> activations_, columns_, grad_a_, grad_b_;
};

// PyTorch's RMSprop step on n elements (torch::optim::RMSprop, defaults otherwise):
// s ← α·s + (1 − α)·g², θ ← θ − lr·g/(√s + ε).
void RmspropUpdate(float* theta, float* square_avg, const float* grad, int64_t n, double lr,
                   double alpha, double eps);

}  // namespace neuromod::systems::penna

#endif  // NEUROMOD_SYSTEMS_PENNA_CONV_AUTOENCODER_STEP_H_
