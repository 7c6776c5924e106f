// int8 conv kernels of the SalNavNet int8 path: u8 activations (zero point 0) x s8 weights -> int32 -> u8.
//
// Arithmetic (the contract every ISA variant meets EXACTLY):
//   acc(y,x,co) = bias[co] + sum_{ky,kx,ci} in(y+ky, x+kx, ci) * w[co][ky][kx][ci]          (int32, exact)
//   out         = clamp((acc * M[co] + 2^(r[co]-1)) >> r[co], 0, 255)   (int64 product, arithmetic shift)
// i.e. a TFLite-style fixed-point multiplier M in [2^30, 2^31) with a total right shift r in [1, 62], rounded
// once, half up; the clamp at 0 is the fused ReLU. Products are u8 * s8 summed in int32: 255 * 127 * 9 * 4096
// < 2^31 for any cin <= 4096, so no intermediate saturates. The AVX2 path widens to int16 and uses VPMADDWD
// (u8 * s8 pairs stay below 2^16, so the pair sums are exact) rather than VPMADDUBSW, whose int16 saturation of
// (a0 w0 + a1 w1) would otherwise differ from this reference (255 * 127 * 2 > 32767). VNNI's VPDPBUSD sums four
// u8 * s8 products into int32 without saturation. NEON widens to int16 (VMLAL); NEON dotprod uses SDOT on
// (a - 128) and adds 128 sum_ci w[co] to the bias, which is exact because (a - 128) fits s8.
//
// Memory: the input is a padded HWC u8 buffer; `in` points at the tap (0, 0) of output pixel (0, 0), i.e. pixel
// (-1, -1) of the image for a 3x3 conv (the caller keeps a 1-pixel border of zeros), and every pixel has
// cin_pad = round_up(cin, 4) channels with the extra channels zero. Output: u8 (requantised) or raw int32
// accumulators (for the EMA conv and the final 1x1), both HWC with caller strides.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "kernels/common/isa.h"

namespace attslam::kernels::cnn {

// Finer than Isa: the int8 CNN picks VNNI over plain AVX2 and dotprod over plain NEON.
enum class QVariant { kScalar, kAvx2, kAvxVnni, kAvx512Vnni, kNeon, kNeonDot };
std::string_view QVariantName(QVariant v);
bool QVariantSupported(QVariant v, const CpuFeatures& cpu = DetectCpuFeatures());
// The best variant inside level `isa` (which the CPU must support).
QVariant BestQVariant(Isa isa, const CpuFeatures& cpu = DetectCpuFeatures());
// Every variant compiled in and supported here, scalar first: what tests sweep.
std::vector<QVariant> SupportedQVariants(const CpuFeatures& cpu = DetectCpuFeatures());

inline int RoundUp(int v, int m) {
  return (v + m - 1) / m * m;
}

// real multiplier -> (M, r) with M 2^-r ~= real; real in (0, 2^30).
struct Requant {
  std::int32_t multiplier = 1 << 30;
  std::int32_t shift = 31;  // total right shift r
};
Requant MakeRequant(double real_multiplier);
// static: per-ISA translation units inline their own copy (no out-of-line copy compiled with AVX-512 flags can be
// picked by the linker for the scalar path).
static inline std::uint8_t RequantizeRelu(std::int32_t acc, Requant q) {
  const std::int64_t v =
      (static_cast<std::int64_t>(acc) * q.multiplier + (std::int64_t{1} << (q.shift - 1))) >> q.shift;
  return static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
}

// Quantised conv weights in the reference layout plus the layout of one variant, packed once at load.
struct QConvWeights {
  int k = 3, cin = 0, cout = 0;
  std::vector<std::int8_t> w;      // [cout][k][k][cin], symmetric per output channel, in [-127, 127]
  std::vector<std::int32_t> bias;  // [cout], in units of s_in s_w[co]
  std::vector<Requant> requant;    // [cout]; unused when the conv outputs int32
};

struct PackedConv {
  QVariant variant = QVariant::kScalar;
  int k = 3, cin = 0, cin_pad = 0, cout = 0, cout_pad = 0, nr = 1;  // nr: output channels per block
  std::vector<std::int8_t> w8;     // scalar: [cout][k][k][cin_pad]; VNNI / dotprod: [cout/nr][k*k][cin_pad/4][nr][4]
  std::vector<std::int16_t> w16;   // AVX2: [cout/nr][k*k][cin_pad/2][nr][2]; NEON: [cout/nr][k*k][cin_pad][nr]
  std::vector<std::int32_t> bias;  // [cout_pad]; dotprod: bias + 128 sum w
  std::vector<Requant> requant;    // [cout_pad]
};
PackedConv PackConv(const QConvWeights& w, QVariant variant);

struct QConvArgs {
  const std::uint8_t* in = nullptr;
  std::size_t in_row_stride = 0, in_pixel_stride = 0;  // bytes; in_pixel_stride >= cin_pad
  int out_h = 0, out_w = 0;
  std::uint8_t* out_u8 = nullptr;                        // requantised + ReLU, or
  std::int32_t* out_i32 = nullptr;                       // raw accumulators (exactly one of the two is set)
  std::size_t out_row_stride = 0, out_pixel_stride = 0;  // elements of the output type; pixel stride >= cout
};
// Output channels [0, cout) of every pixel are written; padding channels of the output are not touched.
using QConvFn = void (*)(const QConvArgs& args, const PackedConv& w);

void qu8s8_conv_relu__scalar(const QConvArgs& args, const PackedConv& w);
#if defined(__x86_64__)
void qu8s8_conv_relu__avx2(const QConvArgs& args, const PackedConv& w);
void qu8s8_conv_relu__avxvnni(const QConvArgs& args, const PackedConv& w);
void qu8s8_conv_relu__avx512vnni(const QConvArgs& args, const PackedConv& w);
#endif
#if defined(__aarch64__)
void qu8s8_conv_relu__neon(const QConvArgs& args, const PackedConv& w);
void qu8s8_conv_relu__neondot(const QConvArgs& args, const PackedConv& w);
#endif
QConvFn SelectQConv(QVariant v);  // aborts if v is not supported here

// 2x2 max-pool stride 2 on u8 HWC (c channels per pixel, caller strides); out is floor(h/2) x floor(w/2).
void u8_maxpool2x2__scalar(const std::uint8_t* in, std::size_t in_row_stride, std::size_t in_pixel_stride, int h, int w,
                           int c, std::uint8_t* out, std::size_t out_row_stride, std::size_t out_pixel_stride);
// Nearest 2x upsampling on u8 HWC: out(y, x) = in(y/2, x/2); out is 2h x 2w.
void u8_upsample2x__scalar(const std::uint8_t* in, std::size_t in_row_stride, std::size_t in_pixel_stride, int h, int w,
                           int c, std::uint8_t* out, std::size_t out_row_stride, std::size_t out_pixel_stride);

// Similarity lambda of cnn_f32.h's f32_similarity_lambda on u8 features (same scale in both frames cancels in
// the cosine). Sums are exact integers (int64); the final ratios are in double. Dense HWC, c channels.
float qu8_similarity_lambda__scalar(const std::uint8_t* a, const std::uint8_t* b, int h, int w, int c,
                                    int max_displacement);

// EMA on the int32 accumulators of the EMA conv, with ReLU and requantisation to u8:
//   x = acc * acc_scale[co];  S = beta x + (1 - beta) S;  out = clamp(round(S / out_scale), 0, 255)   (fp32)
// acc is dense HWC (c channels), state is h*w*c floats, out has caller strides.
void qs32_ema_relu_qu8__scalar(const std::int32_t* acc, const float* acc_scale, int h, int w, int c, float beta,
                               float inv_out_scale, float* state, std::uint8_t* out, std::size_t out_row_stride,
                               std::size_t out_pixel_stride);

// SIMD variants of the four non-conv ops, with the scalar signatures above and the same results bit for bit.
// Integer parts (pool, upsample, the lambda's dot products) are exact by construction; the float parts run the
// scalar expressions in the scalar order, one IEEE operation at a time (the lambda's double part is one template,
// SimilarityLambda in qu8_ops_internal.h, that every variant, scalar included, instantiates with its own integer
// dots; the EMA's vector lanes repeat EmaReluOne's operation sequence): every file holding one of these ops,
// scalar included, is compiled with -ffp-contract=off (kernels/cnn/CMakeLists.txt), so no compiler fuses a
// multiply-add on one path but not the other; the EMA's nearbyint is round-half-even in the default rounding
// mode, as is VROUNDPS / FRINTI in the current rounding direction. The lambda's dots need c <= 32768 (int32 lanes:
// 255^2 c < 2^31). Variants without a specific version of an op use the next lower one (SelectQOps).
#if defined(__x86_64__)
void u8_maxpool2x2__avx2(const std::uint8_t* in, std::size_t in_row_stride, std::size_t in_pixel_stride, int h, int w,
                         int c, std::uint8_t* out, std::size_t out_row_stride, std::size_t out_pixel_stride);
void u8_upsample2x__avx2(const std::uint8_t* in, std::size_t in_row_stride, std::size_t in_pixel_stride, int h, int w,
                         int c, std::uint8_t* out, std::size_t out_row_stride, std::size_t out_pixel_stride);
float qu8_similarity_lambda__avx2(const std::uint8_t* a, const std::uint8_t* b, int h, int w, int c,
                                  int max_displacement);
float qu8_similarity_lambda__avxvnni(const std::uint8_t* a, const std::uint8_t* b, int h, int w, int c,
                                     int max_displacement);
float qu8_similarity_lambda__avx512vnni(const std::uint8_t* a, const std::uint8_t* b, int h, int w, int c,
                                        int max_displacement);
void qs32_ema_relu_qu8__avx2(const std::int32_t* acc, const float* acc_scale, int h, int w, int c, float beta,
                             float inv_out_scale, float* state, std::uint8_t* out, std::size_t out_row_stride,
                             std::size_t out_pixel_stride);
#endif
#if defined(__aarch64__)
void u8_maxpool2x2__neon(const std::uint8_t* in, std::size_t in_row_stride, std::size_t in_pixel_stride, int h, int w,
                         int c, std::uint8_t* out, std::size_t out_row_stride, std::size_t out_pixel_stride);
void u8_upsample2x__neon(const std::uint8_t* in, std::size_t in_row_stride, std::size_t in_pixel_stride, int h, int w,
                         int c, std::uint8_t* out, std::size_t out_row_stride, std::size_t out_pixel_stride);
float qu8_similarity_lambda__neon(const std::uint8_t* a, const std::uint8_t* b, int h, int w, int c,
                                  int max_displacement);
float qu8_similarity_lambda__neondot(const std::uint8_t* a, const std::uint8_t* b, int h, int w, int c,
                                     int max_displacement);
void qs32_ema_relu_qu8__neon(const std::int32_t* acc, const float* acc_scale, int h, int w, int c, float beta,
                             float inv_out_scale, float* state, std::uint8_t* out, std::size_t out_row_stride,
                             std::size_t out_pixel_stride);
#endif

// The non-conv ops of one variant, resolved once (aborts if v is not supported here).
struct QOps {
  decltype(&u8_maxpool2x2__scalar) maxpool2x2 = &u8_maxpool2x2__scalar;
  decltype(&u8_upsample2x__scalar) upsample2x = &u8_upsample2x__scalar;
  decltype(&qu8_similarity_lambda__scalar) similarity_lambda = &qu8_similarity_lambda__scalar;
  decltype(&qs32_ema_relu_qu8__scalar) ema_relu = &qs32_ema_relu_qu8__scalar;
};
QOps SelectQOps(QVariant v);

}  // namespace attslam::kernels::cnn
