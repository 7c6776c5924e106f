// Scalar references of the int8 kernels, weight packing for every variant, and variant dispatch (convs and ops).
#include <algorithm>
#include <cmath>

#include "kernels/cnn/qu8_conv.h"
#include "kernels/cnn/qu8_ops_internal.h"
#include "kernels/common/status.h"

namespace attslam::kernels::cnn {

std::string_view QVariantName(QVariant v) {
  switch (v) {
    case QVariant::kScalar:
      return "scalar";
    case QVariant::kAvx2:
      return "avx2";
    case QVariant::kAvxVnni:
      return "avxvnni";
    case QVariant::kAvx512Vnni:
      return "avx512vnni";
    case QVariant::kNeon:
      return "neon";
    case QVariant::kNeonDot:
      return "neondot";
  }
  return "unknown";
}

bool QVariantSupported(QVariant v, const CpuFeatures& cpu) {
  switch (v) {
    case QVariant::kScalar:
      return true;
#if defined(__x86_64__)
    case QVariant::kAvx2:
      return cpu.avx2;
    case QVariant::kAvxVnni:
      return cpu.avx2 && cpu.avxvnni;
    case QVariant::kAvx512Vnni:
      return cpu.avx512vnni;
#endif
#if defined(__aarch64__)
    case QVariant::kNeon:
      return cpu.neon;
    case QVariant::kNeonDot:
      return cpu.neon && cpu.neon_dotprod;
#endif
    default:
      return false;
  }
}

QVariant BestQVariant(Isa isa, const CpuFeatures& cpu) {
  ATTSLAM_CHECK(IsaSupported(isa, cpu));
  const QVariant order[] = {QVariant::kAvx512Vnni, QVariant::kAvxVnni, QVariant::kAvx2, QVariant::kNeonDot,
                            QVariant::kNeon};
  if (isa == Isa::kScalar) return QVariant::kScalar;
  for (QVariant v : order) {
    const bool in_level = isa == Isa::kAvx2
                              ? (v == QVariant::kAvx512Vnni || v == QVariant::kAvxVnni || v == QVariant::kAvx2)
                              : (v == QVariant::kNeonDot || v == QVariant::kNeon);
    if (in_level && QVariantSupported(v, cpu)) return v;
  }
  return QVariant::kScalar;
}

std::vector<QVariant> SupportedQVariants(const CpuFeatures& cpu) {
  std::vector<QVariant> out;
  for (QVariant v : {QVariant::kScalar, QVariant::kAvx2, QVariant::kAvxVnni, QVariant::kAvx512Vnni, QVariant::kNeon,
                     QVariant::kNeonDot}) {
    if (QVariantSupported(v, cpu)) out.push_back(v);
  }
  return out;
}

QConvFn SelectQConv(QVariant v) {
  ATTSLAM_CHECK(QVariantSupported(v));
  switch (v) {
    case QVariant::kScalar:
      return &qu8s8_conv_relu__scalar;
#if defined(__x86_64__)
    case QVariant::kAvx2:
      return &qu8s8_conv_relu__avx2;
    case QVariant::kAvxVnni:
      return &qu8s8_conv_relu__avxvnni;
    case QVariant::kAvx512Vnni:
      return &qu8s8_conv_relu__avx512vnni;
#endif
#if defined(__aarch64__)
    case QVariant::kNeon:
      return &qu8s8_conv_relu__neon;
    case QVariant::kNeonDot:
      return &qu8s8_conv_relu__neondot;
#endif
    default:
      break;
  }
  ATTSLAM_CHECK(false && "variant supported by the CPU but not compiled into this build");
  return nullptr;
}

Requant MakeRequant(double real) {
  ATTSLAM_CHECK(real > 0.0 && real < 1073741824.0);
  int e = 0;
  const double m = std::frexp(real, &e);  // real = m 2^e, m in [0.5, 1)
  std::int64_t mq = std::llround(m * 2147483648.0);
  if (mq == (std::int64_t{1} << 31)) mq /= 2, ++e;
  Requant q;
  q.multiplier = static_cast<std::int32_t>(mq);
  q.shift = 31 - e;
  // Multipliers too small for 62 bits of shift are flushed to a harmless minimum (their outputs round to 0).
  if (q.shift > 62) q.multiplier = static_cast<std::int32_t>(mq >> (q.shift - 62)), q.shift = 62;
  ATTSLAM_CHECK(q.shift >= 1);
  return q;
}

PackedConv PackConv(const QConvWeights& src, QVariant variant) {
  ATTSLAM_CHECK(src.k == 1 || src.k == 3);
  ATTSLAM_CHECK(src.w.size() == static_cast<std::size_t>(src.cout) * src.k * src.k * src.cin);
  ATTSLAM_CHECK(src.bias.size() == static_cast<std::size_t>(src.cout));
  PackedConv p;
  p.variant = variant, p.k = src.k, p.cin = src.cin, p.cout = src.cout;
  p.cin_pad = RoundUp(src.cin, 4);
  switch (variant) {
    case QVariant::kAvx512Vnni:
      p.nr = 16;
      break;
    case QVariant::kScalar:
      p.nr = 1;
      break;
    default:
      p.nr = 8;
      break;
  }
  p.cout_pad = RoundUp(src.cout, p.nr);
  const int taps = src.k * src.k;
  auto wref = [&](int co, int t, int ci) -> int {
    if (co >= src.cout || ci >= src.cin) return 0;
    return src.w[(static_cast<std::size_t>(co) * taps + t) * src.cin + ci];
  };
  p.bias.assign(p.cout_pad, 0);
  p.requant.assign(p.cout_pad, Requant{});
  for (int co = 0; co < src.cout; ++co) {
    p.bias[co] = src.bias[co];
    if (!src.requant.empty()) p.requant[co] = src.requant[co];
  }
  const int blocks = p.cout_pad / p.nr;
  switch (variant) {
    case QVariant::kScalar:
      p.w8.resize(static_cast<std::size_t>(p.cout_pad) * taps * p.cin_pad);
      for (int co = 0; co < p.cout_pad; ++co)
        for (int t = 0; t < taps; ++t)
          for (int ci = 0; ci < p.cin_pad; ++ci)
            p.w8[(static_cast<std::size_t>(co) * taps + t) * p.cin_pad + ci] =
                static_cast<std::int8_t>(wref(co, t, ci));
      break;
    case QVariant::kAvx2:
      p.w16.reserve(static_cast<std::size_t>(p.cout_pad) * taps * p.cin_pad);
      for (int b = 0; b < blocks; ++b)
        for (int t = 0; t < taps; ++t)
          for (int ci = 0; ci < p.cin_pad; ci += 2)
            for (int j = 0; j < p.nr; ++j)
              for (int e = 0; e < 2; ++e) p.w16.push_back(static_cast<std::int16_t>(wref(b * p.nr + j, t, ci + e)));
      break;
    case QVariant::kNeon:
      p.w16.reserve(static_cast<std::size_t>(p.cout_pad) * taps * p.cin_pad);
      for (int b = 0; b < blocks; ++b)
        for (int t = 0; t < taps; ++t)
          for (int ci = 0; ci < p.cin_pad; ++ci)
            for (int j = 0; j < p.nr; ++j) p.w16.push_back(static_cast<std::int16_t>(wref(b * p.nr + j, t, ci)));
      break;
    case QVariant::kAvxVnni:
    case QVariant::kAvx512Vnni:
    case QVariant::kNeonDot:
      p.w8.reserve(static_cast<std::size_t>(p.cout_pad) * taps * p.cin_pad);
      for (int b = 0; b < blocks; ++b)
        for (int t = 0; t < taps; ++t)
          for (int ci = 0; ci < p.cin_pad; ci += 4)
            for (int j = 0; j < p.nr; ++j)
              for (int e = 0; e < 4; ++e) p.w8.push_back(static_cast<std::int8_t>(wref(b * p.nr + j, t, ci + e)));
      if (variant == QVariant::kNeonDot) {
        // sum_ci a w = sum_ci (a - 128) w + 128 sum_ci w
        for (int co = 0; co < src.cout; ++co) {
          std::int32_t s = 0;
          for (int t = 0; t < taps; ++t)
            for (int ci = 0; ci < src.cin; ++ci) s += wref(co, t, ci);
          p.bias[co] += 128 * s;
        }
      }
      break;
  }
  return p;
}

void qu8s8_conv_relu__scalar(const QConvArgs& a, const PackedConv& w) {
  ATTSLAM_CHECK(w.variant == QVariant::kScalar && (a.out_u8 != nullptr) != (a.out_i32 != nullptr));
  const int taps = w.k * w.k;
  for (int y = 0; y < a.out_h; ++y) {
    for (int x = 0; x < a.out_w; ++x) {
      for (int co = 0; co < w.cout; ++co) {
        std::int32_t acc = w.bias[co];
        const std::int8_t* wt = &w.w8[static_cast<std::size_t>(co) * taps * w.cin_pad];
        for (int ky = 0; ky < w.k; ++ky) {
          for (int kx = 0; kx < w.k; ++kx, wt += w.cin_pad) {
            const std::uint8_t* in = a.in + (y + ky) * a.in_row_stride + (x + kx) * a.in_pixel_stride;
            for (int ci = 0; ci < w.cin_pad; ++ci) acc += static_cast<std::int32_t>(in[ci]) * wt[ci];
          }
        }
        const std::size_t o = y * a.out_row_stride + x * a.out_pixel_stride + co;
        if (a.out_u8 != nullptr) {
          a.out_u8[o] = RequantizeRelu(acc, w.requant[co]);
        } else {
          a.out_i32[o] = acc;
        }
      }
    }
  }
}

void u8_maxpool2x2__scalar(const std::uint8_t* in, std::size_t irs, std::size_t ips, int h, int w, int c,
                           std::uint8_t* out, std::size_t ors, std::size_t ops) {
  for (int y = 0; y < h / 2; ++y) {
    for (int x = 0; x < w / 2; ++x) {
      const std::uint8_t* p = in + 2 * y * irs + 2 * x * ips;
      std::uint8_t* o = out + y * ors + x * ops;
      for (int ch = 0; ch < c; ++ch) {
        o[ch] = std::max(std::max(p[ch], p[ips + ch]), std::max(p[irs + ch], p[irs + ips + ch]));
      }
    }
  }
}

void u8_upsample2x__scalar(const std::uint8_t* in, std::size_t irs, std::size_t ips, int h, int w, int c,
                           std::uint8_t* out, std::size_t ors, std::size_t ops) {
  for (int y = 0; y < 2 * h; ++y) {
    for (int x = 0; x < 2 * w; ++x) {
      const std::uint8_t* p = in + (y / 2) * irs + (x / 2) * ips;
      std::copy(p, p + c, out + y * ors + x * ops);
    }
  }
}

float qu8_similarity_lambda__scalar(const std::uint8_t* a, const std::uint8_t* b, int h, int w, int c, int d) {
  auto energy = [c](const std::uint8_t* p) {
    std::int64_t s = 0;
    for (int ch = 0; ch < c; ++ch) s += static_cast<std::int32_t>(p[ch]) * p[ch];
    return s;
  };
  auto cross = [c](const std::uint8_t* p, const std::uint8_t* q, std::int64_t* pq, std::int64_t* qq) {
    std::int64_t s = 0, e = 0;
    for (int ch = 0; ch < c; ++ch)
      s += static_cast<std::int32_t>(p[ch]) * q[ch], e += static_cast<std::int32_t>(q[ch]) * q[ch];
    *pq = s, *qq = e;
  };
  return SimilarityLambda(a, b, h, w, c, d, energy, cross);
}

void qs32_ema_relu_qu8__scalar(const std::int32_t* acc, const float* acc_scale, int h, int w, int c, float beta,
                               float inv_out_scale, float* state, std::uint8_t* out, std::size_t ors, std::size_t ops) {
  const float omb = 1.0f - beta;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = (static_cast<std::size_t>(y) * w + x) * c;
      std::uint8_t* o = out + y * ors + x * ops;
      for (int ch = 0; ch < c; ++ch)
        o[ch] = EmaReluOne(acc[i + ch], acc_scale[ch], beta, omb, inv_out_scale, &state[i + ch]);
    }
  }
}

QOps SelectQOps(QVariant v) {
  ATTSLAM_CHECK(QVariantSupported(v));
  QOps o;  // scalar
#if defined(__x86_64__)
  if (v == QVariant::kAvx2 || v == QVariant::kAvxVnni || v == QVariant::kAvx512Vnni) {
    // Pool, upsample and the EMA are memory-bound: the 256-bit AVX2 versions serve the VNNI variants too.
    o.maxpool2x2 = &u8_maxpool2x2__avx2;
    o.upsample2x = &u8_upsample2x__avx2;
    o.ema_relu = &qs32_ema_relu_qu8__avx2;
    o.similarity_lambda = v == QVariant::kAvx512Vnni ? &qu8_similarity_lambda__avx512vnni
                          : v == QVariant::kAvxVnni  ? &qu8_similarity_lambda__avxvnni
                                                     : &qu8_similarity_lambda__avx2;
  }
#endif
#if defined(__aarch64__)
  if (v == QVariant::kNeon || v == QVariant::kNeonDot) {
    o.maxpool2x2 = &u8_maxpool2x2__neon;
    o.upsample2x = &u8_upsample2x__neon;
    o.ema_relu = &qs32_ema_relu_qu8__neon;
    o.similarity_lambda = v == QVariant::kNeonDot ? &qu8_similarity_lambda__neondot : &qu8_similarity_lambda__neon;
  }
#endif
  return o;
}

}  // namespace attslam::kernels::cnn
