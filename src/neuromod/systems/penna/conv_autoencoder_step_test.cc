#include "neuromod/systems/penna/conv_autoencoder_step.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "neuromod/core/rng.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/systems/penna/autoencoders.h"

namespace neuromod::systems::penna {
namespace {
namespace conv_autoencoder_step_test {

constexpr int kPixels = 3 * 32 * 32;
using Params = std::array<const float*, ConvAutoencoderStep::kParameters>;
using Grads = std::array<float*, ConvAutoencoderStep::kParameters>;

AutoencoderOptions ConvOptions(bool fused) {
  AutoencoderOptions o;
  o.kind = "conv";
  o.observation_shape = {32, 32, 3};
  o.learning_rate = 0.0005;
  o.fused = fused;
  return o;
}

// HWC images with a few grey levels, as the ray-cast T-maze renders them.
std::vector<uint8_t> Images(int n, uint64_t seed) {
  Rng rng(seed);
  std::vector<uint8_t> v(static_cast<size_t>(n * kPixels));
  for (auto& b : v) b = static_cast<uint8_t>(rng.Below(4) * 85);
  return v;
}

std::vector<float> ModelLayout(Autoencoder& ae, const std::vector<uint8_t>& images, int n) {
  const torch::Tensor x = ae.ToInput(images, n);
  return {x.data_ptr<float>(), x.data_ptr<float>() + x.numel()};
}

Params PointersOf(const std::vector<torch::Tensor>& params) {
  Params p{};
  for (size_t i = 0; i < p.size(); ++i) p[i] = params[i].data_ptr<float>();
  return p;
}

struct GradientBuffers {
  std::vector<std::vector<float>> storage;
  Grads pointers{};
  GradientBuffers() {
    for (int i = 0; i < ConvAutoencoderStep::kParameters; ++i) {
      storage.emplace_back(static_cast<size_t>(ConvAutoencoderStep::ParameterSize(i)), -7.0f);
      pointers[static_cast<size_t>(i)] = storage.back().data();
    }
  }
};

// Autograd's loss Σ_r w_r Σ BCE and gradients on the module's parameters.
double AutogradGradient(Autoencoder& ae, const std::vector<uint8_t>& images, int n,
                        const std::vector<float>& weights, std::vector<torch::Tensor>& grads) {
  for (auto& p : ae.parameters()) p.mutable_grad() = torch::Tensor();
  const torch::Tensor x = ae.ToInput(images, n);
  const torch::Tensor bce =
      torch::binary_cross_entropy(ae.Reconstruct(x), x, {}, at::Reduction::None);
  const torch::Tensor loss = (bce.reshape({n, -1}).sum(1) * torch::tensor(weights)).sum();
  loss.backward();
  grads.clear();
  for (auto& p : ae.parameters()) grads.push_back(p.grad().clone());
  return loss.item<double>();
}

void ExpectClose(const std::vector<float>& fast, const torch::Tensor& reference, double tolerance,
                 const std::string& what) {
  ASSERT_EQ(static_cast<int64_t>(fast.size()), reference.numel()) << what;
  const float* r = reference.contiguous().data_ptr<float>();
  const double scale = reference.abs().max().item<double>();
  double worst = 0.0;
  for (size_t e = 0; e < fast.size(); ++e)
    worst = std::max(worst, std::abs(static_cast<double>(fast[e]) - r[e]));
  EXPECT_LE(worst, tolerance * std::max(scale, 1e-6)) << what << " (max |g| " << scale << ")";
}

TEST(ConvAutoencoderStep, ParameterSizesArePyTorchs) {
  Autoencoder ae(ConvOptions(true), 1);
  const auto params = ae.parameters();
  ASSERT_EQ(params.size(), 16u);
  for (int i = 0; i < 16; ++i) {
    EXPECT_EQ(params[static_cast<size_t>(i)].numel(), ConvAutoencoderStep::ParameterSize(i)) << i;
  }
  EXPECT_EQ(ConvAutoencoderStep::ParameterSize(0), 16 * 3 * 3 * 3);   // Conv2d [16, 3, 3, 3]
  EXPECT_EQ(ConvAutoencoderStep::ParameterSize(14), 16 * 3 * 4 * 4);  // ConvT [16, 3, 4, 4]
}

// All weights 0 and biases 0 except the last two layers': every activation before the output
// is relu(bias) = 0 except the last hidden layer's, relu(b6[i]) everywhere, and the output is
// sigmoid(b7[o]) at every pixel. Then by hand: L = Σ_r w_r Σ_o 1024·BCE(y_o, t), ∂L/∂b7[o] =
// Σ_r w_r·1024·(y_o − t) and ∂L/∂W7[i][o][u][v] = relu(b6[i])·Σ_r w_r·225·(y_o − t) (each
// kernel offset meets 15 × 15 input positions); every other gradient is 0 (W7 = 0).
TEST(ConvAutoencoderStep, HandValuesWithConstantActivations) {
  std::vector<std::vector<float>> params;
  for (int i = 0; i < 16; ++i) params.emplace_back(ConvAutoencoderStep::ParameterSize(i), 0.0f);
  for (int i = 0; i < 16; ++i) params[13][static_cast<size_t>(i)] = i % 2 == 0 ? 0.25f : -1.0f;
  params[15] = {0.5f, -1.0f, 2.0f};
  Params p{};
  for (size_t i = 0; i < 16; ++i) p[i] = params[i].data();
  const float t = 0.2f;  // every input pixel
  std::vector<float> x(2 * kPixels, t);
  const std::vector<float> w = {0.75f, 0.25f};
  GradientBuffers g;
  ConvAutoencoderStep step;
  const double loss = step.Gradient(p, x.data(), w.data(), 2, g.pointers);
  double expected_loss = 0.0;
  for (int o = 0; o < 3; ++o) {
    const double y = 1.0 / (1.0 + std::exp(-params[15][static_cast<size_t>(o)]));
    expected_loss += 1024.0 * -(t * std::log(y) + (1.0 - t) * std::log(1.0 - y));
    EXPECT_NEAR(g.storage[15][static_cast<size_t>(o)], 1024.0 * (y - t), 1e-5 * 1024) << o;
    for (int i = 0; i < 16; ++i) {
      const double a = std::max(0.0f, params[13][static_cast<size_t>(i)]);
      for (int uv = 0; uv < 16; ++uv) {
        EXPECT_NEAR(g.storage[14][static_cast<size_t>((i * 3 + o) * 16 + uv)], a * 225.0 * (y - t),
                    1e-5 * 225);
      }
    }
  }
  EXPECT_NEAR(loss, expected_loss, 1e-6 * expected_loss);  // Σ_r w_r = 1
  for (int i = 0; i < 14; ++i) {
    for (float v : g.storage[static_cast<size_t>(i)]) ASSERT_EQ(v, 0.0f) << "parameter " << i;
  }
}

// Loss and every parameter gradient equal LibTorch autograd's on several batches of random
// weights (each batch after a few RMSprop steps) and inputs, duplicate rows included.
TEST(ConvAutoencoderStep, GradientMatchesAutograd) {
  Autoencoder ae(ConvOptions(false), 21);
  ConvAutoencoderStep step;
  for (int batch = 0; batch < 4; ++batch) {
    const int n = 1 + 3 * batch;  // 1, 4, 7, 10 rows
    auto images = Images(n, 30 + static_cast<uint64_t>(batch));
    if (n > 2) std::copy_n(images.begin(), kPixels, images.begin() + 2 * kPixels);  // row 2 = 0
    std::vector<float> w(static_cast<size_t>(n));
    for (int r = 0; r < n; ++r) w[static_cast<size_t>(r)] = (r + 1.0f) / (n * kPixels);
    std::vector<torch::Tensor> reference;
    const double expected = AutogradGradient(ae, images, n, w, reference);
    const auto x = ModelLayout(ae, images, n);
    GradientBuffers g;
    const double loss =
        step.Gradient(PointersOf(ae.parameters()), x.data(), w.data(), n, g.pointers);
    EXPECT_NEAR(loss, expected, 1e-5 * std::abs(expected)) << "batch " << batch;
    for (size_t i = 0; i < 16; ++i) {
      ExpectClose(g.storage[i], reference[i], 1e-4,
                  "batch " + std::to_string(batch) + " parameter " + std::to_string(i));
    }
    // Move the weights on (LibTorch's step) so later batches see trained, not initial, ones.
    for (int s = 0; s < 5; ++s) ae.TrainStep(ae.ToInput(images, n), torch::tensor(w));
  }
}

// A batch with repeated rows: the distinct rows weighted by their counts give the full batch's
// loss and gradient.
TEST(ConvAutoencoderStep, DeduplicatedBatchMatchesTheFullBatch) {
  Autoencoder ae(ConvOptions(true), 5);
  const auto distinct = Images(2, 6);
  std::vector<uint8_t> batch;  // rows a, b, a, a
  for (int row : {0, 1, 0, 0}) {
    batch.insert(batch.end(), distinct.begin() + row * kPixels,
                 distinct.begin() + (row + 1) * kPixels);
  }
  const float unit = 1.0f / (4 * kPixels);
  const std::vector<float> full_w(4, unit), dedup_w = {3 * unit, unit};
  const auto full_x = ModelLayout(ae, batch, 4), dedup_x = ModelLayout(ae, distinct, 2);
  ConvAutoencoderStep step;
  GradientBuffers full, dedup;
  const auto p = PointersOf(ae.parameters());
  const double lf = step.Gradient(p, full_x.data(), full_w.data(), 4, full.pointers);
  const double ld = step.Gradient(p, dedup_x.data(), dedup_w.data(), 2, dedup.pointers);
  EXPECT_NEAR(lf, ld, 1e-6 * lf);
  for (size_t i = 0; i < 16; ++i) {
    ExpectClose(dedup.storage[i], torch::tensor(full.storage[i]), 1e-5, std::to_string(i));
  }
}

// Two steps by hand: s1 = 0.01·g², θ1 = θ0 − lr·g/(√s1 + ε); s2 = 0.99·s1 + 0.01·h².
TEST(ConvAutoencoderStep, RmspropUpdateByHand) {
  std::vector<float> theta = {1.0f, -2.0f, 0.5f}, s(3, 0.0f);
  const std::vector<float> g = {0.5f, -0.1f, 0.0f}, h = {1.0f, 0.2f, 0.3f};
  RmspropUpdate(theta.data(), s.data(), g.data(), 3, 0.01, 0.99, 1e-8);
  EXPECT_NEAR(s[0], 0.0025, 1e-9);
  EXPECT_NEAR(theta[0], 1.0 - 0.01 * 0.5 / (0.05 + 1e-8), 1e-6);  // 0.9 = θ − 10·lr·sign(g)
  EXPECT_NEAR(theta[1], -2.0 + 0.1, 1e-6);
  EXPECT_EQ(theta[2], 0.5f);  // zero gradient: no move
  RmspropUpdate(theta.data(), s.data(), h.data(), 3, 0.01, 0.99, 1e-8);
  const double s0 = 0.99 * 0.0025 + 0.01 * 1.0;
  EXPECT_NEAR(s[0], s0, 1e-8);
  EXPECT_NEAR(theta[0], 0.9 - 0.01 * 1.0 / std::sqrt(s0), 1e-6);
  EXPECT_NEAR(theta[2], 0.5 - 0.01 * 0.3 / std::sqrt(0.0009), 1e-6);
}

TEST(ConvAutoencoderStep, EncodeMatchesTheEncoderModule) {
  Autoencoder ae(ConvOptions(true), 9);
  const auto images = Images(3, 10);
  std::vector<float> reference(24), fast(24);
  ae.Encode(images, 3, reference);
  const auto x = ModelLayout(ae, images, 3);
  ConvAutoencoderStep step;
  step.Encode(PointersOf(ae.parameters()), x.data(), 3, fast.data());
  for (size_t e = 0; e < 24; ++e) EXPECT_NEAR(fast[e], reference[e], 1e-5) << e;
}

// The fused step (gradient + RMSprop) follows LibTorch's autograd + optim::RMSprop over several
// steps from the same initial weights.
TEST(ConvAutoencoderStep, FusedStepMatchesLibTorchRmsprop) {
  Autoencoder fused(ConvOptions(true), 12), reference(ConvOptions(false), 12);
  for (int s = 0; s < 8; ++s) {
    const int n = 1 + s % 4;
    const auto images = Images(n, 50 + static_cast<uint64_t>(s));
    std::vector<float> w(static_cast<size_t>(n), 1.0f / (n * kPixels));
    const auto x = ModelLayout(fused, images, n);
    const double lf = fused.FusedConvStep(x.data(), w.data(), n);
    const double lr = reference.TrainStep(reference.ToInput(images, n), torch::tensor(w));
    ASSERT_NEAR(lf, lr, 1e-5 * lr) << "step " << s;
  }
  const auto a = fused.parameters(), b = reference.parameters();
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(torch::allclose(a[i], b[i], 1e-4, 1e-6))
        << "parameter " << i << ": max diff " << (a[i] - b[i]).abs().max().item<float>();
  }
}

// Training a generation is deterministic per seed, reduces the loss, and the RMSprop state
// survives Save/Load (one more generation from both is bit-identical).
TEST(ConvAutoencoderStep, TrainIsDeterministicAndResumable) {
  AutoencoderOptions o = ConvOptions(true);
  o.epochs = 2;
  o.batches_per_epoch = 8;
  const auto images = Images(6, 13);
  evolution::ObservationBuffer buffer(60);
  std::vector<uint16_t> ids;
  for (int i = 0; i < 60; ++i) ids.push_back(static_cast<uint16_t>(i % 6 == 5 ? 5 : i % 3));
  buffer.Push(ids);
  auto pixels = [&](int id) {
    return std::span<const uint8_t>(images).subspan(static_cast<size_t>(id) * kPixels, kPixels);
  };
  Autoencoder a(o, 3), b(o, 3);
  Rng ra(1), rb(1);
  const double first = a.Train(buffer, pixels, ra);
  EXPECT_EQ(first, b.Train(buffer, pixels, rb));
  for (size_t i = 0; i < 16; ++i) EXPECT_TRUE(torch::equal(a.parameters()[i], b.parameters()[i]));
  EXPECT_LT(a.Train(buffer, pixels, ra), first);
  std::stringstream stream;
  a.Save(stream);
  Autoencoder restored(o, 99);
  restored.Load(stream);
  Rng r1(5), r2(5);
  a.Train(buffer, pixels, r1);
  restored.Train(buffer, pixels, r2);
  const auto p = a.parameters(), q = restored.parameters();
  for (size_t i = 0; i < p.size(); ++i) EXPECT_TRUE(torch::equal(p[i], q[i])) << i;
}

}  // namespace conv_autoencoder_step_test
}  // namespace
}  // namespace neuromod::systems::penna
