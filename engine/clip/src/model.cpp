// CLIP ViT towers as plain ATen ops on frozen weight tensors. Autograd
// records the ops because the input may require grad; weights never do.
#include "r3m/clip/model.h"

#include <ATen/ATen.h>

#include <cmath>
#include <set>
#include <vector>

#include "fused_ops.h"
#include "r3m/core/errors.h"

namespace r3m::clip {

namespace {

// ======================================================================
// Weight lookup with named, actionable errors
// ======================================================================

const at::Tensor& find(const StateDict& w, const std::string& name) {
  const auto it = w.find(name);
  if (it == w.end()) throw ModelError("CLIP weights lack tensor " + name + "; the file is incomplete or not a CLIP model");
  return it->second;
}

std::string shape_string(at::IntArrayRef shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? "," : "") + std::to_string(shape[i]);
  return s + "]";
}

// The tensor, checked against `shape`, as contiguous fp32.
at::Tensor take(const StateDict& w, const std::string& name, std::vector<int64_t> shape) {
  const at::Tensor& t = find(w, name);
  if (t.sizes() != at::IntArrayRef(shape))
    throw ModelError("CLIP tensor " + name + " has shape " + shape_string(t.sizes()) + ", expected " +
                     shape_string(shape));
  if (!at::isFloatingType(t.scalar_type())) throw ModelError("CLIP tensor " + name + " is not floating point");
  return t.to(at::kFloat).contiguous().detach().set_requires_grad(false);
}

int64_t count_layers(const StateDict& w, const std::string& prefix) {
  std::set<std::string> layers;
  for (const auto& [name, t] : w) {
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string rest = name.substr(prefix.size());
    layers.insert(rest.substr(0, rest.find('.')));
  }
  return static_cast<int64_t>(layers.size());
}

int64_t dim(const StateDict& w, const std::string& name, int64_t d, int64_t rank) {
  const at::Tensor& t = find(w, name);
  if (t.dim() != rank)
    throw ModelError("CLIP tensor " + name + " has shape " + shape_string(t.sizes()) + ", expected rank " +
                     std::to_string(rank));
  return t.size(d);
}

// ======================================================================
// Weights
// ======================================================================

// Matmul weights are stored once, in the compute dtype (bf16 copies are cast
// here, never per call); norms and embeddings stay fp32.
struct Linear {
  at::Tensor weight, bias;  // [out,in], [out]
};

struct Block {
  at::Tensor ln_1_w, ln_1_b, ln_2_w, ln_2_b;
  Linear in_proj, out_proj, c_fc, c_proj;
};

struct Tower {
  std::vector<Block> blocks;
  int64_t heads = 0;
};

struct Vision {
  at::Tensor patch_proj;  // conv1 as a [3*p*p, width] matrix, compute dtype
  at::Tensor class_embedding, positional_embedding, ln_pre_w, ln_pre_b, ln_post_w, ln_post_b, proj;
  Tower tower;
};

struct Text {
  at::Tensor token_embedding, positional_embedding, ln_final_w, ln_final_b, projection, causal_mask;
  Tower tower;
};

Linear take_linear(const StateDict& w, const std::string& weight, const std::string& bias, int64_t out, int64_t in,
                   at::ScalarType dtype) {
  return {take(w, weight, {out, in}).to(dtype), take(w, bias, {out}).to(dtype)};
}

// in_proj with the attention scale 1/sqrt(head_dim) folded into its query
// rows: the scores need no extra pass over q.
Linear take_in_proj(const StateDict& w, const std::string& p, int64_t width, int64_t heads, at::ScalarType dtype) {
  at::Tensor weight = take(w, p + "attn.in_proj_weight", {3 * width, width}).clone();
  at::Tensor bias = take(w, p + "attn.in_proj_bias", {3 * width}).clone();
  const double scale = 1.0 / std::sqrt(static_cast<double>(width / heads));
  weight.narrow(0, 0, width).mul_(scale);
  bias.narrow(0, 0, width).mul_(scale);
  return {weight.to(dtype), bias.to(dtype)};
}

Tower take_tower(const StateDict& w, const std::string& prefix, int64_t layers, int64_t width, at::ScalarType dtype) {
  Tower tower;
  tower.heads = width / 64;
  for (int64_t i = 0; i < layers; ++i) {
    const std::string p = prefix + std::to_string(i) + ".";
    Block b;
    b.ln_1_w = take(w, p + "ln_1.weight", {width});
    b.ln_1_b = take(w, p + "ln_1.bias", {width});
    b.ln_2_w = take(w, p + "ln_2.weight", {width});
    b.ln_2_b = take(w, p + "ln_2.bias", {width});
    b.in_proj = take_in_proj(w, p, width, tower.heads, dtype);
    b.out_proj = take_linear(w, p + "attn.out_proj.weight", p + "attn.out_proj.bias", width, width, dtype);
    b.c_fc = take_linear(w, p + "mlp.c_fc.weight", p + "mlp.c_fc.bias", 4 * width, width, dtype);
    b.c_proj = take_linear(w, p + "mlp.c_proj.weight", p + "mlp.c_proj.bias", width, 4 * width, dtype);
    tower.blocks.push_back(std::move(b));
  }
  return tower;
}

// ======================================================================
// Forward pass
// ======================================================================

// The input is cast to the weights' dtype (a no-op in fp32); in bf16 the
// result stays bf16, so activations between two matmuls never round-trip
// through fp32.
at::Tensor linear(const at::Tensor& x, const Linear& l) {
  return at::linear(x.to(l.weight.scalar_type()), l.weight, l.bias);
}

at::Tensor layer_norm(const at::Tensor& x, const at::Tensor& w, const at::Tensor& b) {
  return at::layer_norm(x, {x.size(-1)}, w, b, 1e-5);
}

// softmax(q k^T [+ mask]) v, heads merged, through out_proj: q [B,heads,Lq,D]
// and k, v [B,heads,L,D] -> [B,Lq,heads*D]. Softmax runs on the compute
// dtype (ATen accumulates bf16 softmax in fp32); the scores were rounded to
// it anyway.
at::Tensor attend(const at::Tensor& q, const at::Tensor& k, const at::Tensor& v, const at::Tensor& mask,
                  const Linear& out_proj) {
  at::Tensor scores = at::matmul(q, k.transpose(-2, -1));
  if (mask.defined()) scores = scores + mask.to(scores.scalar_type());
  const at::Tensor out = at::matmul(at::softmax(scores, -1), v);
  return linear(out.transpose(1, 2).reshape({q.size(0), q.size(2), -1}), out_proj);
}

// nn.MultiheadAttention with a fused in_proj (scale folded in); x [B,L,W]
// -> [B,L,W] in the compute dtype.
at::Tensor attention(const at::Tensor& x, const Block& b, int64_t heads, const at::Tensor& mask) {
  const int64_t batch = x.size(0), length = x.size(1), width = x.size(2), head_dim = width / heads;
  // unbind, not three selects: its backward is one stack, where each
  // select's backward zero-fills the whole [3,...] gradient and they are summed.
  const std::vector<at::Tensor> qkv =
      linear(x, b.in_proj).view({batch, length, 3, heads, head_dim}).permute({2, 0, 3, 1, 4}).unbind(0);
  return attend(qkv[0], qkv[1], qkv[2], mask, b.out_proj);
}

at::Tensor mlp(const at::Tensor& x, const Block& b) {
  return linear(detail::quick_gelu(linear(layer_norm(x, b.ln_2_w, b.ln_2_b), b.c_fc)), b.c_proj);
}

// Residuals stay fp32: x + (bf16 branch) promotes inside the add kernel,
// with no separate cast pass.
at::Tensor run_blocks(at::Tensor x, const Tower& tower, std::size_t count, const at::Tensor& mask) {
  for (std::size_t i = 0; i < count; ++i) {
    const Block& b = tower.blocks[i];
    x = x + attention(layer_norm(x, b.ln_1_w, b.ln_1_b), b, tower.heads, mask);
    x = x + mlp(x, b);
  }
  return x;
}

// A block's output at the class token alone [B,W], from x [B,L,W]. The
// image embedding reads nothing else of the last block, whose other rows
// would cost their query, output projection and MLP: 10 of the 12 W^2
// multiply-adds per row (the keys and values of every row are still needed).
at::Tensor class_token_block(const at::Tensor& x, const Block& b, int64_t heads) {
  const int64_t batch = x.size(0), length = x.size(1), width = x.size(2), head_dim = width / heads;
  const at::Tensor h = layer_norm(x, b.ln_1_w, b.ln_1_b);
  const Linear q_proj{b.in_proj.weight.narrow(0, 0, width), b.in_proj.bias.narrow(0, 0, width)};
  const Linear kv_proj{b.in_proj.weight.narrow(0, width, 2 * width), b.in_proj.bias.narrow(0, width, 2 * width)};
  const at::Tensor q = linear(h.narrow(1, 0, 1), q_proj).view({batch, 1, heads, head_dim}).transpose(1, 2);
  const std::vector<at::Tensor> kv =
      linear(h, kv_proj).view({batch, length, 2, heads, head_dim}).permute({2, 0, 3, 1, 4}).unbind(0);
  const at::Tensor cls = x.narrow(1, 0, 1) + attend(q, kv[0], kv[1], {}, b.out_proj);
  return (cls + mlp(cls, b)).squeeze(1);
}

}  // namespace

// ======================================================================
// Size inference (as the reference's build_model)
// ======================================================================

ClipHParams infer_hparams(const StateDict& w) {
  if (!w.count("visual.proj")) {
    if (w.count("visual.layer1.0.conv1.weight") || w.count("visual.attnpool.c_proj.weight"))
      throw ModelError("this is a ResNet CLIP checkpoint (RN50 family); TextR3Mesh supports the ViT models "
                       "(ViT-B/32, ViT-B/16, ViT-L/14, ViT-L/14@336px)");
    throw ModelError("CLIP weights lack tensor visual.proj; the file is not a CLIP ViT model");
  }
  ClipHParams h;
  h.vision_width = dim(w, "visual.conv1.weight", 0, 4);
  h.vision_patch_size = dim(w, "visual.conv1.weight", 3, 4);
  h.vision_layers = count_layers(w, "visual.transformer.resblocks.");
  const int64_t tokens = dim(w, "visual.positional_embedding", 0, 2);
  const auto grid = static_cast<int64_t>(std::lround(std::sqrt(static_cast<double>(tokens - 1))));
  if (grid * grid + 1 != tokens)
    throw ModelError("CLIP tensor visual.positional_embedding has " + std::to_string(tokens) +
                     " rows, which is not 1 + a square patch grid");
  h.image_resolution = h.vision_patch_size * grid;
  h.vision_heads = h.vision_width / 64;
  h.embed_dim = dim(w, "text_projection", 1, 2);
  h.context_length = dim(w, "positional_embedding", 0, 2);
  h.vocab_size = dim(w, "token_embedding.weight", 0, 2);
  h.text_width = dim(w, "ln_final.weight", 0, 1);
  h.text_heads = h.text_width / 64;
  h.text_layers = count_layers(w, "transformer.resblocks.");
  if (h.vision_heads < 1 || h.text_heads < 1 || h.vision_layers < 1 || h.text_layers < 1)
    throw ModelError("CLIP weights describe an empty model (widths below 64 or no residual blocks)");
  return h;
}

struct ClipModel::Impl {
  ClipHParams h;
  ClipOptions options;
  Vision vision;
  Text text;
  double logit_scale = 0.0;
  at::ScalarType compute_dtype() const { return options.precision == Precision::BFloat16 ? at::kBFloat16 : at::kFloat; }
};

ClipModel::ClipModel(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}

ClipModel ClipModel::from_state_dict(const StateDict& w, const ClipOptions& options) {
  auto impl = std::make_shared<Impl>();
  const ClipHParams h = infer_hparams(w);
  impl->h = h;
  impl->options = options;
  impl->options.precision = effective_precision(options.precision);
  const at::ScalarType dtype = impl->compute_dtype();
  const int64_t vw = h.vision_width, tw = h.text_width, grid = h.image_resolution / h.vision_patch_size;
  Vision& v = impl->vision;
  v.patch_proj = take(w, "visual.conv1.weight", {vw, 3, h.vision_patch_size, h.vision_patch_size})
                     .reshape({vw, -1})
                     .t()
                     .contiguous()
                     .to(dtype);
  v.class_embedding = take(w, "visual.class_embedding", {vw});
  v.positional_embedding = take(w, "visual.positional_embedding", {grid * grid + 1, vw});
  v.ln_pre_w = take(w, "visual.ln_pre.weight", {vw});
  v.ln_pre_b = take(w, "visual.ln_pre.bias", {vw});
  v.ln_post_w = take(w, "visual.ln_post.weight", {vw});
  v.ln_post_b = take(w, "visual.ln_post.bias", {vw});
  v.proj = take(w, "visual.proj", {vw, h.embed_dim});
  v.tower = take_tower(w, "visual.transformer.resblocks.", h.vision_layers, vw, dtype);
  Text& t = impl->text;
  t.token_embedding = take(w, "token_embedding.weight", {h.vocab_size, tw});
  t.positional_embedding = take(w, "positional_embedding", {h.context_length, tw});
  t.ln_final_w = take(w, "ln_final.weight", {tw});
  t.ln_final_b = take(w, "ln_final.bias", {tw});
  t.projection = take(w, "text_projection", {tw, h.embed_dim});
  t.tower = take_tower(w, "transformer.resblocks.", h.text_layers, tw, dtype);
  t.causal_mask = at::full({h.context_length, h.context_length}, -INFINITY).triu(1);
  impl->logit_scale = std::exp(take(w, "logit_scale", {}).item<double>());
  return ClipModel(std::move(impl));
}

at::Tensor ClipModel::encode_text(const at::Tensor& tokens) const {
  const Impl& m = *impl_;
  if (tokens.dim() != 2 || tokens.size(1) != m.h.context_length || tokens.scalar_type() != at::kLong)
    throw InputError("text tokens must be int64 [B," + std::to_string(m.h.context_length) + "], got " +
                     shape_string(tokens.sizes()));
  if (tokens.numel() > 0 && (tokens.min().item<int64_t>() < 0 || tokens.max().item<int64_t>() >= m.h.vocab_size))
    throw InputError("text token ids must lie in [0," + std::to_string(m.h.vocab_size) + ")");
  at::Tensor x = at::embedding(m.text.token_embedding, tokens) + m.text.positional_embedding;
  x = run_blocks(x, m.text.tower, m.text.tower.blocks.size(), m.text.causal_mask);
  x = layer_norm(x, m.text.ln_final_w, m.text.ln_final_b);
  const at::Tensor eot = tokens.argmax(-1);
  const int64_t batch = x.size(0), length = x.size(1);
  const at::Tensor rows = at::arange(batch, tokens.options()) * length + eot;
  const at::Tensor pooled = x.reshape({batch * length, x.size(2)}).index_select(0, rows);
  return at::matmul(pooled, m.text.projection);
}

at::Tensor ClipModel::encode_image(const at::Tensor& images) const {
  const Impl& m = *impl_;
  const int64_t r = m.h.image_resolution;
  if (images.dim() != 4 || images.size(1) != 3 || images.size(2) != r || images.size(3) != r ||
      images.scalar_type() != at::kFloat)
    throw InputError("images must be float32 [B,3," + std::to_string(r) + "," + std::to_string(r) + "], got " +
                     shape_string(images.sizes()) + "; resize with prepare_renders()");
  const int64_t batch = images.size(0), width = m.h.vision_width, p = m.h.vision_patch_size, g = r / p;
  // conv1 (kernel = stride = patch) as patchify + one matmul: libtorch's CPU
  // convolution takes a slow path for this shape (measured ~10x slower).
  // The cast comes first so the patchify copy moves half the bytes in bf16.
  const at::Tensor patches = images.to(m.compute_dtype())
                                 .reshape({batch, 3, g, p, g, p})
                                 .permute({0, 2, 4, 1, 3, 5})
                                 .reshape({batch, g * g, -1});
  at::Tensor x = at::matmul(patches, m.vision.patch_proj).to(at::kFloat);
  const at::Tensor cls = m.vision.class_embedding.view({1, 1, width}).expand({batch, 1, width});
  x = at::cat({cls, x}, 1) + m.vision.positional_embedding;
  x = layer_norm(x, m.vision.ln_pre_w, m.vision.ln_pre_b);
  const Tower& tower = m.vision.tower;
  x = run_blocks(x, tower, tower.blocks.size() - 1, {});
  x = class_token_block(x, tower.blocks.back(), tower.heads);
  x = layer_norm(x, m.vision.ln_post_w, m.vision.ln_post_b);
  return at::matmul(x, m.vision.proj);
}

double ClipModel::logit_scale() const { return impl_->logit_scale; }
const ClipHParams& ClipModel::hparams() const { return impl_->h; }
const ClipOptions& ClipModel::options() const { return impl_->options; }

}  // namespace r3m::clip
