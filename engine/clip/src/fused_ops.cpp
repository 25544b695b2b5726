// Branch-free loops so GCC vectorizes them; target_clones builds AVX-512 and
// AVX2 copies next to the baseline and picks one at load time (ifunc).
#include "fused_ops.h"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <torch/csrc/autograd/custom_function.h>

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace r3m::clip::detail {

namespace {

constexpr float kGeluScale = 1.702f;
constexpr int64_t kGrain = 1 << 14;

inline float bits_to_float(std::uint32_t u) {
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

inline std::uint32_t float_to_bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

inline float load(float v) { return v; }
inline float load(std::uint16_t v) { return bits_to_float(static_cast<std::uint32_t>(v) << 16); }
inline void store(float& out, float v) { out = v; }
inline void store(std::uint16_t& out, float v) {  // round to nearest even, as c10::BFloat16 does
  const std::uint32_t u = float_to_bits(v);
  out = static_cast<std::uint16_t>((u + 0x7FFFu + ((u >> 16) & 1u)) >> 16);
}

// e^x to ~2 ulp on [-87, 88] (Cephes expf), clamped outside. The rounding
// is an int conversion of a positive value, not floorf: GCC does not inline
// floorf without -fno-trapping-math, and a call stops vectorization.
inline float fast_exp(float x) {
  x = x < -87.0f ? -87.0f : (x > 88.0f ? 88.0f : x);
  const auto biased = static_cast<std::int32_t>(x * 1.44269504088896341f + 127.5f);  // round(x log2 e) + 127 >= 1
  const auto n = static_cast<float>(biased - 127);
  const float r = x - n * 0.693359375f + n * 2.12194440e-4f;
  float p = 1.9875691500e-4f;
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  p = p * r * r + r + 1.0f;
  return p * bits_to_float(static_cast<std::uint32_t>(biased) << 23);
}

inline float quick_sigmoid(float x) { return 1.0f / (1.0f + fast_exp(-kGeluScale * x)); }

template <typename T>
inline void gelu_forward_loop(const T* x, T* y, int64_t n) {
  for (int64_t i = 0; i < n; ++i) {
    const float v = load(x[i]);
    store(y[i], v * quick_sigmoid(v));
  }
}

// d/dx x s(ax) = s + a x s (1 - s)
template <typename T>
inline void gelu_backward_loop(const T* x, const T* g, T* out, int64_t n) {
  for (int64_t i = 0; i < n; ++i) {
    const float v = load(x[i]);
    const float s = quick_sigmoid(v);
    store(out[i], load(g[i]) * s * (1.0f + kGeluScale * v * (1.0f - s)));
  }
}

// bf16 goes through fp32 scratch blocks: GCC vectorizes the fused loop with
// the conversions inside it badly (register spills, far slower than fp32),
// and the three plain loops well (docs/clip.md has the figures).
constexpr int64_t kBlock = 512;

inline void to_float(const std::uint16_t* in, float* out, int64_t n) {
  for (int64_t i = 0; i < n; ++i) out[i] = load(in[i]);
}
inline void to_bf16(const float* in, std::uint16_t* out, int64_t n) {
  for (int64_t i = 0; i < n; ++i) store(out[i], in[i]);
}

#define R3M_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
R3M_CLONES void gelu_forward_f32(const float* x, float* y, int64_t n) { gelu_forward_loop(x, y, n); }
R3M_CLONES void gelu_forward_bf16(const std::uint16_t* x, std::uint16_t* y, int64_t n) {
  float in[kBlock], out[kBlock];
  for (int64_t b = 0; b < n; b += kBlock) {
    const int64_t m = std::min(kBlock, n - b);
    to_float(x + b, in, m);
    gelu_forward_loop(in, out, m);
    to_bf16(out, y + b, m);
  }
}
R3M_CLONES void gelu_backward_f32(const float* x, const float* g, float* out, int64_t n) {
  gelu_backward_loop(x, g, out, n);
}
R3M_CLONES void gelu_backward_bf16(const std::uint16_t* x, const std::uint16_t* g, std::uint16_t* out, int64_t n) {
  float xs[kBlock], gs[kBlock], os[kBlock];
  for (int64_t b = 0; b < n; b += kBlock) {
    const int64_t m = std::min(kBlock, n - b);
    to_float(x + b, xs, m);
    to_float(g + b, gs, m);
    gelu_backward_loop(xs, gs, os, m);
    to_bf16(os, out + b, m);
  }
}
#undef R3M_CLONES

template <typename T>
const T* data_as(const at::Tensor& t) {
  return reinterpret_cast<const T*>(t.data_ptr());
}
template <typename T>
T* mutable_data_as(at::Tensor& t) {
  return reinterpret_cast<T*>(t.data_ptr());
}

at::Tensor quick_gelu_forward(const at::Tensor& x) {
  at::Tensor y = at::empty_like(x);
  const bool bf16 = x.scalar_type() == at::kBFloat16;
  at::parallel_for(0, x.numel(), kGrain, [&](int64_t begin, int64_t end) {
    if (bf16) {
      gelu_forward_bf16(data_as<std::uint16_t>(x) + begin, mutable_data_as<std::uint16_t>(y) + begin, end - begin);
    } else {
      gelu_forward_f32(data_as<float>(x) + begin, mutable_data_as<float>(y) + begin, end - begin);
    }
  });
  return y;
}

at::Tensor quick_gelu_backward(const at::Tensor& x, const at::Tensor& grad) {
  const at::Tensor g = grad.to(x.scalar_type()).contiguous();
  at::Tensor out = at::empty_like(x);
  const bool bf16 = x.scalar_type() == at::kBFloat16;
  at::parallel_for(0, x.numel(), kGrain, [&](int64_t begin, int64_t end) {
    if (bf16) {
      gelu_backward_bf16(data_as<std::uint16_t>(x) + begin, data_as<std::uint16_t>(g) + begin,
                         mutable_data_as<std::uint16_t>(out) + begin, end - begin);
    } else {
      gelu_backward_f32(data_as<float>(x) + begin, data_as<float>(g) + begin, mutable_data_as<float>(out) + begin,
                        end - begin);
    }
  });
  return out;
}

class QuickGeluFunction : public torch::autograd::Function<QuickGeluFunction> {
 public:
  static at::Tensor forward(torch::autograd::AutogradContext* ctx, const at::Tensor& x) {
    ctx->save_for_backward({x});
    return quick_gelu_forward(x);
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    return {quick_gelu_backward(ctx->get_saved_variables()[0], grads[0])};
  }
};

}  // namespace

at::Tensor quick_gelu(const at::Tensor& x) {
  TORCH_CHECK(x.scalar_type() == at::kFloat || x.scalar_type() == at::kBFloat16,
              "quick_gelu takes float32 or bfloat16, got ", x.scalar_type());
  return QuickGeluFunction::apply(x.contiguous());
}

}  // namespace r3m::clip::detail
