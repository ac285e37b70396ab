#include "neuromod/systems/penna/autoencoders.h"

#include <gtest/gtest.h>

#include <sstream>

#include "neuromod/core/error.h"
#include "neuromod/nn/libtorch.h"

namespace neuromod::systems::penna {
namespace {
namespace autoencoders_test {

std::vector<uint8_t> Images(int n, int pixels, uint64_t seed) {
  Rng rng(seed);
  std::vector<uint8_t> v(static_cast<size_t>(n * pixels));
  for (auto& b : v) b = static_cast<uint8_t>(rng.Below(3) * 127);  // {0, 127, 254}
  return v;
}

TEST(Autoencoder, FcShapesAndLatentsAreReluOutputs) {
  Autoencoder ae({}, 1);  // Table 3.1: 144-64-16-64-144
  EXPECT_EQ(ae.latent_size(), 16);
  const auto images = Images(3, 144, 2);
  std::vector<float> latents(3 * 16);
  ae.Encode(images, 3, latents);
  for (float z : latents) EXPECT_GE(z, 0.0f);
  const auto x = ae.ToInput(images, 3);
  EXPECT_EQ(x.sizes(), (std::vector<int64_t>{3, 144}));
  EXPECT_NEAR(x[0][0].item<float>(), images[0] / 255.0f, 1e-7);
  const auto y = ae.Reconstruct(x);
  EXPECT_EQ(y.sizes(), x.sizes());
  EXPECT_GE(y.min().item<float>(), 0.0f);  // the output layer has a ReLU too
  // PyTorch's default init: |w| ≤ 1/√144 in the first layer.
  EXPECT_LE(ae.parameters()[0].abs().max().item<float>(), 1.0f / 12.0f);
}

TEST(Autoencoder, ConvShapesFollowTable32) {
  AutoencoderOptions o;
  o.kind = "conv";
  o.observation_shape = {32, 32, 3};
  o.learning_rate = 0.0005;
  Autoencoder ae(o, 1);
  EXPECT_EQ(ae.latent_size(), 8);  // 32 → 15 → 7 → 3 → 1, 8 channels
  const auto images = Images(2, 32 * 32 * 3, 3);
  const auto x = ae.ToInput(images, 2);
  EXPECT_EQ(x.sizes(), (std::vector<int64_t>{2, 3, 32, 32}));
  // HWC → CHW: channel 1 of pixel (0, 0) is byte 1.
  EXPECT_NEAR(x[0][1][0][0].item<float>(), images[1] / 255.0f, 1e-7);
  const auto y = ae.Reconstruct(x);
  EXPECT_EQ(y.sizes(), x.sizes());
  EXPECT_GT(y.min().item<float>(), 0.0f);  // sigmoid output
  EXPECT_LT(y.max().item<float>(), 1.0f);
  std::vector<float> latents(16);
  ae.Encode(images, 2, latents);
  AutoencoderOptions wrong;
  wrong.kind = "conv";
  EXPECT_THROW(Autoencoder(wrong, 1), UsageError);  // 12x12 observations
}

// The first SGD-with-momentum step is θ ← θ − lr·∇L (the momentum buffer starts at ∇L), with
// L the mean squared error over the batch.
TEST(Autoencoder, FirstSgdStepIsLearningRateTimesGradient) {
  Autoencoder ae({}, 4);
  const auto images = Images(4, 144, 5);
  const auto x = ae.ToInput(images, 4);
  std::vector<torch::Tensor> before;
  for (auto& p : ae.parameters()) before.push_back(p.detach().clone());
  // Gradient of the mean squared error by autograd on the same parameters.
  for (auto& p : ae.parameters()) p.mutable_grad() = torch::Tensor();
  auto loss = ae.Loss(ae.Reconstruct(x), x);
  loss.backward();
  std::vector<torch::Tensor> grads;
  for (auto& p : ae.parameters()) grads.push_back(p.grad().clone());
  const double step_loss = ae.TrainStep(x, torch::full({4}, 1.0f / (4 * 144)));
  EXPECT_NEAR(step_loss, loss.item<double>(), 1e-6);
  const auto after = ae.parameters();
  for (size_t i = 0; i < after.size(); ++i) {
    EXPECT_TRUE(torch::allclose(after[i], before[i] - 0.001 * grads[i], 1e-5, 1e-7)) << i;
  }
}

// A batch with repeated observations: weighting the distinct rows by their counts gives the
// full batch's loss and update.
TEST(Autoencoder, DeduplicatedBatchMatchesTheFullBatch) {
  Autoencoder full({}, 6), dedup({}, 6);
  const auto distinct = Images(2, 144, 7);
  std::vector<uint8_t> batch;  // rows: a, a, b, a (counts 3 and 1)
  for (int row : {0, 0, 1, 0}) {
    batch.insert(batch.end(), distinct.begin() + row * 144, distinct.begin() + (row + 1) * 144);
  }
  const double lf = full.TrainStep(full.ToInput(batch, 4), torch::full({4}, 1.0f / (4 * 144)));
  const double ld = dedup.TrainStep(dedup.ToInput(distinct, 2),
                                    torch::tensor({3.0f / (4 * 144), 1.0f / (4 * 144)}));
  EXPECT_NEAR(lf, ld, 1e-7);
  const auto a = full.parameters(), b = dedup.parameters();
  for (size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(torch::allclose(a[i], b[i], 1e-5, 1e-7));
}

// The hand-differentiated fc step equals LibTorch's autograd + optim::SGD (momentum 0.9) over
// many steps, from the same initial weights.
TEST(Autoencoder, FusedFcStepMatchesAutograd) {
  AutoencoderOptions slow_options;
  slow_options.fused = false;
  Autoencoder fused({}, 11), autograd(slow_options, 11);
  for (int step = 0; step < 40; ++step) {
    const int rows = 1 + step % 5;
    const auto images = Images(rows, 144, 100 + static_cast<uint64_t>(step));
    std::vector<float> x(images.size()), w(static_cast<size_t>(rows));
    for (size_t e = 0; e < x.size(); ++e) x[e] = images[e] / 255.0f;
    for (int r = 0; r < rows; ++r) w[static_cast<size_t>(r)] = (r + 1.0f) / (rows * 144.0f);
    const double lf = fused.FusedStep(x.data(), w.data(), rows);
    const double la = autograd.TrainStep(autograd.ToInput(images, rows), torch::tensor(w));
    ASSERT_NEAR(lf, la, 1e-6 * std::max(1.0, std::abs(la))) << "step " << step;
  }
  const auto a = fused.parameters(), b = autograd.parameters();
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(torch::allclose(a[i], b[i], 1e-4, 1e-6)) << "parameter " << i;
  }
}

TEST(Autoencoder, TrainingOnTheBufferReducesTheLossAndSaveLoadRoundTrips) {
  AutoencoderOptions o;
  o.epochs = 5;
  Autoencoder ae(o, 8);
  const auto images = Images(5, 144, 9);
  evolution::ObservationBuffer buffer(100);
  std::vector<uint16_t> ids;
  for (int i = 0; i < 100; ++i) ids.push_back(static_cast<uint16_t>(i % 5));
  buffer.Push(ids);
  auto pixels = [&](int id) {
    return std::span<const uint8_t>(images).subspan(static_cast<size_t>(id) * 144, 144);
  };
  const auto x = ae.ToInput(images, 5);
  const double before = ae.Loss(ae.Reconstruct(x), x).item<double>();
  Rng rng(1);
  ae.Train(buffer, pixels, rng);
  const double after = ae.Loss(ae.Reconstruct(x), x).item<double>();
  EXPECT_LT(after, before);
  std::stringstream stream;
  ae.Save(stream);
  Autoencoder restored(o, 99);
  restored.Load(stream);
  EXPECT_NEAR(restored.Loss(restored.Reconstruct(x), x).item<double>(), after, 1e-9);
  // The momentum buffers come back too: one more generation of training from both is equal.
  Rng r1(5), r2(5);
  ae.Train(buffer, pixels, r1);
  restored.Train(buffer, pixels, r2);
  const auto p = ae.parameters(), q = restored.parameters();
  for (size_t i = 0; i < p.size(); ++i) EXPECT_TRUE(torch::equal(p[i], q[i])) << i;
}

}  // namespace autoencoders_test
}  // namespace
}  // namespace neuromod::systems::penna
