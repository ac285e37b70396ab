#include "neuromod/systems/penna/autoencoders.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>

#include "neuromod/core/error.h"

namespace neuromod::systems::penna {
namespace {
using internal::Concat;

// PyTorch's default init for Linear / Conv / ConvTranspose weights and biases: U(±1/√fan_in),
// fan_in = size(1) × receptive field (for ConvTranspose, size(1) is its output channels, as
// PyTorch computes it).
void DefaultInit(torch::nn::Module& module, at::Generator& generator) {
  torch::NoGradGuard no_grad;
  for (auto& layer : module.children()) {
    auto params = layer->named_parameters(/*recurse=*/false);
    if (!params.contains("weight")) continue;
    torch::Tensor weight = params["weight"];
    int64_t fan_in = weight.size(1);
    for (int64_t d = 2; d < weight.dim(); ++d) fan_in *= weight.size(d);
    const double bound = 1.0 / std::sqrt(static_cast<double>(fan_in));
    weight.uniform_(-bound, bound, generator);
    if (params.contains("bias")) params["bias"].uniform_(-bound, bound, generator);
  }
}
}  // namespace

Autoencoder::Autoencoder(const AutoencoderOptions& options, uint64_t seed) : options_(options) {
  if (options.epochs < 0 || options.batches_per_epoch < 0 || options.batch_size < 1) {
    throw UsageError(Concat("autoencoder: epochs ", options.epochs, ", batches ",
                            options.batches_per_epoch, ", batch size ", options.batch_size,
                            " must be >= 0, >= 0, >= 1"));
  }
  pixels_ = 1;
  for (int64_t d : options.observation_shape) pixels_ *= d;
  at::Generator generator = at::make_generator<at::CPUGeneratorImpl>(seed);
  namespace nn = torch::nn;
  if (options.kind == "fc") {
    encoder_ = nn::Sequential(nn::Linear(pixels_, 64), nn::ReLU(), nn::Linear(64, 16), nn::ReLU());
    decoder_ = nn::Sequential(nn::Linear(16, 64), nn::ReLU(), nn::Linear(64, pixels_), nn::ReLU());
    latent_size_ = 16;
    DefaultInit(*encoder_, generator);
    DefaultInit(*decoder_, generator);
    std::vector<torch::Tensor> params = parameters();
    optimizer_ = std::make_unique<torch::optim::SGD>(
        params, torch::optim::SGDOptions(options.learning_rate).momentum(options.momentum));
  } else if (options.kind == "conv") {
    const auto& s = options.observation_shape;
    if (s.size() != 3 || s[0] != 32 || s[1] != 32 || s[2] != 3) {
      throw UsageError("autoencoder: the conv autoencoder (Table 3.2) takes 32x32x3 observations");
    }
    auto conv = [](int64_t in, int64_t out) {
      return nn::Conv2d(nn::Conv2dOptions(in, out, 3).stride(2));
    };
    auto deconv = [](int64_t in, int64_t out, int64_t k) {
      return nn::ConvTranspose2d(nn::ConvTranspose2dOptions(in, out, k).stride(2));
    };
    encoder_ = nn::Sequential(conv(3, 16), nn::ReLU(), conv(16, 32), nn::ReLU(), conv(32, 32),
                              nn::ReLU(), conv(32, 8), nn::ReLU());
    decoder_ = nn::Sequential(deconv(8, 32, 3), nn::ReLU(), deconv(32, 32, 3), nn::ReLU(),
                              deconv(32, 16, 3), nn::ReLU(), deconv(16, 3, 4), nn::Sigmoid());
    latent_size_ = 8;
    DefaultInit(*encoder_, generator);
    DefaultInit(*decoder_, generator);
    std::vector<torch::Tensor> params = parameters();
    optimizer_ = std::make_unique<torch::optim::RMSprop>(
        params, torch::optim::RMSpropOptions(options.learning_rate));
  } else {
    throw UsageError(Concat("autoencoder: kind '", options.kind, "' (allowed: fc, conv)"));
  }
}

Autoencoder::~Autoencoder() = default;

std::vector<torch::Tensor> Autoencoder::parameters() const {
  std::vector<torch::Tensor> params = encoder_->parameters();
  for (auto& p : decoder_->parameters()) params.push_back(p);
  return params;
}

torch::Tensor Autoencoder::ToInput(std::span<const uint8_t> observations, int n) const {
  NEUROMOD_CHECK(observations.size() == static_cast<size_t>(n * pixels_), "observations of ",
                 observations.size(), " bytes for ", n, " × ", pixels_);
  torch::Tensor bytes =
      torch::from_blob(const_cast<uint8_t*>(observations.data()), {n, pixels_}, torch::kUInt8);
  torch::Tensor x = bytes.to(torch::kFloat32).div_(255.0);
  if (options_.kind == "conv") x = x.view({n, 32, 32, 3}).permute({0, 3, 1, 2}).contiguous();
  return x;
}

torch::Tensor Autoencoder::Reconstruct(const torch::Tensor& inputs) {
  return decoder_->forward(encoder_->forward(inputs));
}

torch::Tensor Autoencoder::Loss(const torch::Tensor& reconstruction,
                                const torch::Tensor& target) const {
  if (options_.kind == "fc") return torch::mse_loss(reconstruction, target);
  return torch::binary_cross_entropy(reconstruction, target);
}

void Autoencoder::Encode(std::span<const uint8_t> observations, int n, std::span<float> latents) {
  NEUROMOD_CHECK(latents.size() == static_cast<size_t>(n * latent_size_), "latent buffer");
  torch::NoGradGuard no_grad;
  torch::Tensor z = encoder_->forward(ToInput(observations, n)).reshape({n, latent_size_});
  std::copy_n(z.contiguous().data_ptr<float>(), latents.size(), latents.data());
}

double Autoencoder::TrainStep(const torch::Tensor& inputs, const torch::Tensor& row_weights) {
  const torch::Tensor reconstruction = Reconstruct(inputs);
  const torch::Tensor elementwise =
      options_.kind == "fc"
          ? (reconstruction - inputs).pow(2)
          : torch::binary_cross_entropy(reconstruction, inputs, {}, at::Reduction::None);
  const torch::Tensor loss = (elementwise.reshape({inputs.size(0), -1}).sum(1) * row_weights).sum();
  optimizer_->zero_grad();
  loss.backward();
  optimizer_->step();
  return loss.item<double>();
}

void Autoencoder::Train(const evolution::ObservationBuffer& buffer, const PixelLookup& pixels,
                        Rng& rng) {
  if (buffer.size() == 0) return;
  std::vector<uint16_t> ids;
  std::vector<uint16_t> rows;
  std::vector<double> counts;
  std::vector<uint8_t> bytes;
  for (int epoch = 0; epoch < options_.epochs; ++epoch) {
    for (int b = 0; b < options_.batches_per_epoch; ++b) {
      buffer.SampleIds(options_.batch_size, rng, ids);
      rows.clear();
      counts.clear();
      if (options_.deduplicate_batches) {
        std::vector<uint16_t> sorted = ids;
        std::sort(sorted.begin(), sorted.end());
        for (uint16_t id : sorted) {
          if (rows.empty() || rows.back() != id) {
            rows.push_back(id);
            counts.push_back(0.0);
          }
          counts.back() += 1.0;
        }
      } else {
        rows = ids;
        counts.assign(ids.size(), 1.0);
      }
      bytes.clear();
      for (uint16_t id : rows) {
        const auto p = pixels(id);
        bytes.insert(bytes.end(), p.begin(), p.end());
      }
      // Mean over the batch's elements: weight count / (batch × pixels) per row.
      const double scale = 1.0 / (static_cast<double>(ids.size()) * static_cast<double>(pixels_));
      torch::Tensor weights =
          torch::tensor(counts, torch::kFloat64).mul_(scale).to(torch::kFloat32);
      TrainStep(ToInput(bytes, static_cast<int>(rows.size())), weights);
    }
  }
}

void Autoencoder::Save(std::ostream& out) const {
  torch::serialize::OutputArchive archive;
  encoder_->save(archive);
  torch::serialize::OutputArchive decoder;
  decoder_->save(decoder);
  archive.write("decoder", decoder);
  torch::serialize::OutputArchive optimizer;
  optimizer_->save(optimizer);
  archive.write("optimizer", optimizer);
  archive.save_to(out);
}

void Autoencoder::Load(std::istream& in) {
  torch::serialize::InputArchive archive;
  archive.load_from(in);
  encoder_->load(archive);
  torch::serialize::InputArchive decoder;
  archive.read("decoder", decoder);
  decoder_->load(decoder);
  torch::serialize::InputArchive optimizer;
  archive.read("optimizer", optimizer);
  optimizer_->load(optimizer);
}

}  // namespace neuromod::systems::penna
