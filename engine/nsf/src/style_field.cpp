#include "r3m/nsf/style_field.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <cmath>
#include <string>

#include "r3m/core/errors.h"

namespace r3m {

namespace {

void check_options(const NsfOptions& o) {
  auto positive = [](double value, const char* name) {
    if (!(value > 0)) throw ConfigError(std::string("nsf.") + name + " must be > 0, got " + std::to_string(value));
  };
  positive(o.sigma, "sigma");
  positive(static_cast<double>(o.fourier_features), "fourier_features");
  positive(static_cast<double>(o.width), "width");
  positive(o.max_displacement, "max_displacement");
  if (o.base_layers < 0 || o.head_layers < 0) throw ConfigError("nsf.base_layers and nsf.head_layers must be >= 0");
}

// PyTorch's default Linear init (U(-1/sqrt(fan_in), 1/sqrt(fan_in))), drawn
// from our own generator so seeding never touches global RNG state.
torch::nn::Linear make_linear(int64_t in, int64_t out, at::Generator& gen, bool zero) {
  torch::nn::Linear layer(in, out);
  torch::NoGradGuard no_grad;
  const double bound = 1.0 / std::sqrt(static_cast<double>(in));
  if (zero) {
    layer->weight.zero_();
    layer->bias.zero_();
  } else {
    layer->weight.uniform_(-bound, bound, gen);
    layer->bias.uniform_(-bound, bound, gen);
  }
  return layer;
}

torch::nn::Sequential make_head(const NsfOptions& o, at::Generator& gen) {
  torch::nn::Sequential head;
  for (int64_t i = 0; i < o.head_layers; ++i) {
    head->push_back(make_linear(o.width, o.width, gen, false));
    head->push_back(torch::nn::ReLU());
  }
  // Zero output layer: iteration 0 renders the input mesh unchanged.
  head->push_back(make_linear(o.width, 3, gen, true));
  return head;
}

// Runs Linear/ReLU stacks with the weights cast to x's dtype. The cast is
// part of the graph, so the fp32 master weights get fp32 gradients.
at::Tensor run(const torch::nn::Sequential& stack, at::Tensor x) {
  for (const auto& module : stack->children()) {
    if (const auto* linear = module->as<torch::nn::Linear>()) {
      const auto dtype = x.scalar_type();
      x = at::linear(x, linear->weight.to(dtype), linear->bias.to(dtype));
    } else {
      TORCH_CHECK(module->as<torch::nn::ReLU>(), "NSF stacks hold only Linear and ReLU modules");
      x = at::relu(x);
    }
  }
  return x;
}

// diag(M) of the mirror across `symmetry`'s plane: -1 on its axis.
at::Tensor mirror_diagonal(Symmetry symmetry) {
  at::Tensor m = at::ones({3});
  m[static_cast<int64_t>(symmetry) - 1] = -1.0;
  return m;
}

}  // namespace

struct NeuralStyleField::Impl {
  NsfOptions options;
  at::Tensor fourier_matrix;  // [3,F] N(0, sigma^2), fixed
  torch::nn::Sequential base, color_head, displacement_head;
};

NeuralStyleField::NeuralStyleField(const NsfOptions& options) : impl_(std::make_unique<Impl>()) {
  check_options(options);
  impl_->options = options;
  at::Generator gen = at::make_generator<at::CPUGeneratorImpl>(options.seed);
  impl_->fourier_matrix = at::empty({3, options.fourier_features}).normal_(0.0, options.sigma, gen);
  impl_->base->push_back(make_linear(3 + 2 * options.fourier_features, options.width, gen, false));
  impl_->base->push_back(torch::nn::ReLU());
  for (int64_t i = 0; i < options.base_layers; ++i) {
    impl_->base->push_back(make_linear(options.width, options.width, gen, false));
    impl_->base->push_back(torch::nn::ReLU());
  }
  impl_->color_head = make_head(options, gen);
  impl_->displacement_head = make_head(options, gen);
}

NeuralStyleField::~NeuralStyleField() = default;
NeuralStyleField::NeuralStyleField(NeuralStyleField&&) noexcept = default;
NeuralStyleField& NeuralStyleField::operator=(NeuralStyleField&&) noexcept = default;

const NsfOptions& NeuralStyleField::options() const { return impl_->options; }

StyleSample NeuralStyleField::forward(const at::Tensor& positions, int64_t iteration, int64_t total_iterations) const {
  return decode(encode(positions, iteration, total_iterations));
}

at::Tensor NeuralStyleField::encode(const at::Tensor& positions, int64_t iteration, int64_t total_iterations) const {
  if (positions.dim() != 2 || positions.size(1) != 3 || positions.scalar_type() != at::kFloat) {
    throw InputError("NSF positions must be float32 [n,3]");
  }
  const NsfOptions& o = impl_->options;
  // f_sym(x) = (f(x) + M f(Mx)) / 2 with M the mirror: f_sym(Mx) = M f_sym(x)
  // holds exactly for any f, and it stays smooth across the plane (folding
  // the input, f(|x|), would tear the mesh there with 3D displacements).
  const at::Tensor points =
      o.symmetry == Symmetry::kNone ? positions : at::cat({positions, positions * mirror_diagonal(o.symmetry)});
  const at::Tensor projected = points.matmul(impl_->fourier_matrix) * (2.0 * M_PI);
  at::Tensor weights = at::ones({o.fourier_features});
  if (o.progressive_encoding) weights = progressive_weights(o.fourier_features, iteration, total_iterations);
  const at::Tensor encoded = at::cat({points, at::sin(projected) * weights, at::cos(projected) * weights}, 1);
  return effective_precision(o.precision) == Precision::BFloat16 ? encoded.to(at::kBFloat16) : encoded;
}

bool NeuralStyleField::encoding_settled(int64_t iteration, int64_t total_iterations) const {
  const NsfOptions& o = impl_->options;
  if (!o.progressive_encoding) return true;
  const at::Tensor weights = progressive_weights(o.fourier_features, iteration, total_iterations);
  return weights.eq(1.0).all().item<bool>();
}

StyleSample NeuralStyleField::decode(const at::Tensor& encoded) const {
  const NsfOptions& o = impl_->options;
  if (encoded.dim() != 2 || encoded.size(1) != 3 + 2 * o.fourier_features) {
    throw InputError("NSF encodings must be [n," + std::to_string(3 + 2 * o.fourier_features) + "], from encode()");
  }
  const at::Tensor hidden = run(impl_->base, encoded);
  StyleSample both;
  both.colors = 0.5 + 0.5 * at::tanh(run(impl_->color_head, hidden).to(at::kFloat));
  both.displacements = bound_norm(run(impl_->displacement_head, hidden).to(at::kFloat), o.max_displacement);
  if (o.symmetry == Symmetry::kNone) return both;
  const at::Tensor mirror = mirror_diagonal(o.symmetry);
  const int64_t n = encoded.size(0) / 2;
  StyleSample out;
  out.colors = 0.5 * (both.colors.slice(0, 0, n) + both.colors.slice(0, n));
  out.displacements = 0.5 * (both.displacements.slice(0, 0, n) + both.displacements.slice(0, n) * mirror);
  return out;
}

std::vector<at::Tensor> NeuralStyleField::parameters() const {
  std::vector<at::Tensor> out;
  for (const auto* module : {&impl_->base, &impl_->color_head, &impl_->displacement_head}) {
    for (const auto& p : (*module)->parameters()) out.push_back(p);
  }
  return out;
}

std::vector<std::pair<std::string, at::Tensor>> NeuralStyleField::named_state() const {
  std::vector<std::pair<std::string, at::Tensor>> out = {{"fourier_matrix", impl_->fourier_matrix}};
  const std::pair<const char*, const torch::nn::Sequential*> parts[] = {
      {"base", &impl_->base}, {"color_head", &impl_->color_head}, {"displacement_head", &impl_->displacement_head}};
  for (const auto& [prefix, module] : parts) {
    for (const auto& p : (*module)->named_parameters()) out.emplace_back(std::string(prefix) + "." + p.key(), p.value());
  }
  return out;
}

at::Tensor progressive_weights(int64_t features, int64_t iteration, int64_t total_iterations) {
  if (total_iterations < 1) throw ConfigError("total iterations must be >= 1 for the progressive encoding");
  const double tau = 2.0 * static_cast<double>(features) / static_cast<double>(total_iterations);
  const at::Tensor index = at::arange(features, at::kFloat);
  return ((static_cast<double>(iteration) - tau * index) / tau).clamp(0.0, 1.0);
}

at::Tensor bound_norm(const at::Tensor& d, double max_norm) {
  // sqrt(|d|^2 + eps^2) keeps the norm and its gradient finite at d = 0.
  const at::Tensor norm = (d.pow(2).sum(1, /*keepdim=*/true) + 1e-24).sqrt();
  return d * (max_norm * at::tanh(norm / max_norm) / norm);
}

}  // namespace r3m
