#include "neuromod/systems/penna/autoencoders.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/nn/modules/activation.h>
#include <torch/nn/modules/conv.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "neuromod/core/error.h"
#include "neuromod/nn/blas.h"
#include "neuromod/nn/checked_load.h"
#include "neuromod/nn/libtorch.h"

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
    for (const auto& p : params) momentum_.push_back(torch::zeros_like(p));
    CacheParameters();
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
    for (const auto& p : params) momentum_.push_back(torch::zeros_like(p));
    CacheParameters();
    conv_step_ = std::make_unique<ConvAutoencoderStep>();
    for (int i = 0; i < ConvAutoencoderStep::kParameters; ++i) {
      NEUROMOD_CHECK(param_numel_[static_cast<size_t>(i)] == ConvAutoencoderStep::ParameterSize(i),
                     "conv parameter ", i);
    }
  } else {
    throw UsageError(Concat("autoencoder: kind '", options.kind, "' (allowed: fc, conv)"));
  }
}

Autoencoder::~Autoencoder() = default;

void Autoencoder::CacheParameters() {
  param_data_.clear();
  momentum_data_.clear();
  param_numel_.clear();
  const auto params = parameters();
  for (size_t i = 0; i < params.size(); ++i) {
    NEUROMOD_CHECK(params[i].is_contiguous() && momentum_[i].is_contiguous(), "parameter ", i);
    param_data_.push_back(params[i].data_ptr<float>());
    momentum_data_.push_back(momentum_[i].data_ptr<float>());
    param_numel_.push_back(params[i].numel());
  }
}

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

namespace {
// y[rows × out] = relu(x[rows × in] · Wᵀ + b).
void LinearRelu(const float* x, int rows, int in, const float* w, const float* b, int out,
                float* y) {
  nn::blas::Gemm(false, true, rows, out, in, 1.0f, x, in, w, in, 0.0f, y, out);
  for (int r = 0; r < rows; ++r) {
    float* row = y + static_cast<ptrdiff_t>(r) * out;
    for (int j = 0; j < out; ++j) {
      const float v = row[j] + b[j];
      row[j] = v > 0.0f ? v : 0.0f;
    }
  }
}

// Backward through y = relu(x·Wᵀ + b): dy ← dy ⊙ 1[y > 0]; dW += dyᵀ·x; db += Σ dy; and, if dx,
// dx = dy·W.
void LinearReluBackward(const float* x, int rows, int in, const float* w, int out, const float* y,
                        float* dy, float* dw, float* db, float* dx) {
  for (int r = 0; r < rows; ++r) {
    for (int j = 0; j < out; ++j) {
      const auto at = static_cast<ptrdiff_t>(r) * out + j;
      dy[at] = y[at] > 0.0f ? dy[at] : 0.0f;
    }
  }
  nn::blas::Gemm(true, false, out, in, rows, 1.0f, dy, out, x, in, 0.0f, dw, in);
  for (int j = 0; j < out; ++j) db[j] = 0.0f;
  for (int r = 0; r < rows; ++r) {
    for (int j = 0; j < out; ++j) db[j] += dy[static_cast<ptrdiff_t>(r) * out + j];
  }
  if (dx != nullptr)
    nn::blas::Gemm(false, false, rows, in, out, 1.0f, dy, out, w, in, 0.0f, dx, in);
}
}  // namespace

double Autoencoder::FusedStep(const float* x, const float* row_weights, int rows) {
  NEUROMOD_CHECK(options_.kind == "fc", "the fused step is the fc autoencoder's");
  const int p = static_cast<int>(pixels_);  // parameters: W1 b1 W2 b2 W3 b3 W4 b4
  const int sizes[5] = {p, 64, 16, 64, p};
  // Activations h0 = x, h1..h4 and their gradients; parameter gradients.
  size_t need = 0;
  for (int l = 1; l <= 4; ++l) need += 2 * static_cast<size_t>(rows * sizes[l]);
  size_t grads = 0;
  for (int64_t n : param_numel_) grads += static_cast<size_t>(n);
  if (scratch_.size() < need + grads) scratch_.resize(need + grads);
  float* h[5];
  float* dh[5];
  h[0] = const_cast<float*>(x);
  dh[0] = nullptr;
  float* cursor = scratch_.data();
  for (int l = 1; l <= 4; ++l) {
    h[l] = cursor;
    cursor += rows * sizes[l];
    dh[l] = cursor;
    cursor += rows * sizes[l];
  }
  float* gparam[8];
  for (int i = 0; i < 8; ++i) {
    gparam[i] = cursor;
    cursor += param_numel_[static_cast<size_t>(i)];
  }
  auto ptr = [&](int i) { return param_data_[static_cast<size_t>(i)]; };
  for (int l = 0; l < 4; ++l) {
    LinearRelu(h[l], rows, sizes[l], ptr(2 * l), ptr(2 * l + 1), sizes[l + 1], h[l + 1]);
  }
  // L = Σ_r w_r Σ_p (y − x)²; dL/dy = 2 w_r (y − x).
  double loss = 0.0;
  for (int r = 0; r < rows; ++r) {
    double row_loss = 0.0;
    for (int j = 0; j < p; ++j) {
      const auto at = static_cast<ptrdiff_t>(r) * p + j;
      const float d = h[4][at] - x[at];
      row_loss += static_cast<double>(d) * d;
      dh[4][at] = 2.0f * row_weights[r] * d;
    }
    loss += row_weights[r] * row_loss;
  }
  for (int l = 3; l >= 0; --l) {
    LinearReluBackward(h[l], rows, sizes[l], ptr(2 * l), sizes[l + 1], h[l + 1], dh[l + 1],
                       gparam[2 * l], gparam[2 * l + 1], l > 0 ? dh[l] : nullptr);
  }
  // PyTorch's SGD with momentum (dampening 0): buf ← μ·buf + g (buf = g on the first step,
  // which a zero buffer gives too); θ ← θ − lr·buf.
  const auto mu = static_cast<float>(options_.momentum);
  const auto lr = static_cast<float>(options_.learning_rate);
  for (int i = 0; i < 8; ++i) {
    float* theta = ptr(i);
    float* buf = momentum_data_[static_cast<size_t>(i)];
    const int64_t n = param_numel_[static_cast<size_t>(i)];
    for (int64_t e = 0; e < n; ++e) {
      buf[e] = mu * buf[e] + gparam[i][e];
      theta[e] -= lr * buf[e];
    }
  }
  return loss;
}

double Autoencoder::FusedConvStep(const float* x, const float* row_weights, int rows) {
  NEUROMOD_CHECK(options_.kind == "conv", "the fused conv step is the conv autoencoder's");
  constexpr int kParameters = ConvAutoencoderStep::kParameters;
  size_t grads = 0;
  for (int64_t n : param_numel_) grads += static_cast<size_t>(n);
  if (scratch_.size() < grads) scratch_.resize(grads);
  std::array<const float*, kParameters> params{};
  std::array<float*, kParameters> gradients{};
  float* cursor = scratch_.data();
  for (size_t i = 0; i < kParameters; ++i) {
    params[i] = param_data_[i];
    gradients[i] = cursor;
    cursor += param_numel_[i];
  }
  const double loss = conv_step_->Gradient(params, x, row_weights, rows, gradients);
  // torch::optim::RMSprop's defaults besides the learning rate: α 0.99, ε 1e-8.
  static const torch::optim::RMSpropOptions defaults;
  for (size_t i = 0; i < kParameters; ++i) {
    RmspropUpdate(param_data_[i], momentum_data_[i], gradients[i], param_numel_[i],
                  options_.learning_rate, defaults.alpha(), defaults.eps());
  }
  return loss;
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

double Autoencoder::Train(const evolution::ObservationBuffer& buffer, const PixelLookup& pixels,
                          Rng& rng) {
  if (buffer.size() == 0) return std::numeric_limits<double>::quiet_NaN();
  double loss_sum = 0.0;
  int64_t steps = 0;
  std::vector<uint16_t> ids;
  std::vector<uint16_t> rows;
  std::vector<double> counts;
  std::vector<uint8_t> bytes;
  std::vector<float> inputs, row_weights;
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
      if (options_.kind == "conv" && options_.fused) {
        // HWC bytes → image-major CHW floats, as ToInput.
        const auto n = static_cast<int>(rows.size());
        inputs.resize(bytes.size());
        for (int r = 0; r < n; ++r) {
          const uint8_t* in = bytes.data() + static_cast<ptrdiff_t>(r) * 3072;
          float* out = inputs.data() + static_cast<ptrdiff_t>(r) * 3072;
          for (int pixel = 0; pixel < 1024; ++pixel) {
            for (int c = 0; c < 3; ++c) {
              out[c * 1024 + pixel] = static_cast<float>(in[pixel * 3 + c]) / 255.0f;
            }
          }
        }
        row_weights.resize(counts.size());
        for (size_t r = 0; r < counts.size(); ++r) {
          row_weights[r] = static_cast<float>(counts[r] * scale);
        }
        loss_sum += FusedConvStep(inputs.data(), row_weights.data(), n);
        ++steps;
        continue;
      }
      if (options_.kind == "fc" && options_.fused) {
        inputs.resize(bytes.size());
        for (size_t e = 0; e < bytes.size(); ++e) inputs[e] = static_cast<float>(bytes[e]) / 255.0f;
        row_weights.resize(counts.size());
        for (size_t r = 0; r < counts.size(); ++r) {
          row_weights[r] = static_cast<float>(counts[r] * scale);
        }
        loss_sum += FusedStep(inputs.data(), row_weights.data(), static_cast<int>(rows.size()));
        ++steps;
        continue;
      }
      torch::Tensor weights =
          torch::tensor(counts, torch::kFloat64).mul_(scale).to(torch::kFloat32);
      loss_sum += TrainStep(ToInput(bytes, static_cast<int>(rows.size())), weights);
      ++steps;
    }
  }
  return steps > 0 ? loss_sum / static_cast<double>(steps)
                   : std::numeric_limits<double>::quiet_NaN();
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
  for (size_t i = 0; i < momentum_.size(); ++i) {
    archive.write("momentum." + std::to_string(i), momentum_[i], /*is_buffer=*/true);
  }
  archive.save_to(out);
}

void Autoencoder::Load(std::istream& in) {
  torch::serialize::InputArchive archive;
  archive.load_from(in);
  neuromod::nn::LoadModuleChecked(*encoder_, archive, "autoencoder checkpoint encoder");
  torch::serialize::InputArchive decoder;
  archive.read("decoder", decoder);
  neuromod::nn::LoadModuleChecked(*decoder_, decoder, "autoencoder checkpoint decoder");
  torch::serialize::InputArchive optimizer;
  archive.read("optimizer", optimizer);
  optimizer_->load(optimizer);
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < momentum_.size(); ++i) {
    torch::Tensor t;
    archive.read("momentum." + std::to_string(i), t, /*is_buffer=*/true);
    momentum_[i].copy_(t);
  }
  if (!momentum_.empty()) CacheParameters();
}

}  // namespace neuromod::systems::penna
