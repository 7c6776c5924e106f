#include "kernels/cnn/model_file.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>
#include <utility>

namespace attslam::kernels::cnn {
namespace {

std::string Shape(const std::vector<std::int64_t>& s) {
  std::string r = "[";
  for (std::size_t i = 0; i < s.size(); ++i) r += (i ? ", " : "") + std::to_string(s[i]);
  return r + "]";
}

std::string FloatText(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v));  // 9 significant digits round-trip a float
  return buf;
}

// ours [cout][k][k][cin] <-> PyTorch OIHW [cout][cin][k][k]
template <typename T>
std::vector<T> OhwiToOihw(const std::vector<T>& w, int cout, int k, int cin) {
  std::vector<T> r(w.size());
  for (int o = 0; o < cout; ++o)
    for (int y = 0; y < k; ++y)
      for (int x = 0; x < k; ++x)
        for (int c = 0; c < cin; ++c)
          r[((static_cast<std::size_t>(o) * cin + c) * k + y) * k + x] =
              w[((static_cast<std::size_t>(o) * k + y) * k + x) * cin + c];
  return r;
}
template <typename T>
std::vector<T> OihwToOhwi(const std::vector<T>& w, int cout, int k, int cin) {
  std::vector<T> r(w.size());
  for (int o = 0; o < cout; ++o)
    for (int c = 0; c < cin; ++c)
      for (int y = 0; y < k; ++y)
        for (int x = 0; x < k; ++x)
          r[((static_cast<std::size_t>(o) * k + y) * k + x) * cin + c] =
              w[((static_cast<std::size_t>(o) * cin + c) * k + y) * k + x];
  return r;
}

std::vector<std::int64_t> Oihw(const ConvSpec& s) {
  return {s.cout, s.cin, s.k, s.k};
}

std::map<std::string, std::string> Metadata(const NetworkConfig& c, const char* precision) {
  return {{"format", kModelFormat},
          {"version", kModelVersion},
          {"precision", precision},
          {"height", std::to_string(c.height)},
          {"width", std::to_string(c.width)},
          {"width_multiplier", FloatText(c.width_multiplier)},
          {"max_displacement", std::to_string(c.max_displacement)}};
}

// Looks tensors up by name, checks dtype and shape, and remembers which ones were read so that the rest can be
// reported as unexpected.
class TensorReader {
 public:
  TensorReader(const SafetensorsFile& f, const std::string& source) : f_(f), src_(source) {}

  Result<const StTensor*> Get(const std::string& name, StDtype dtype, const std::vector<std::int64_t>& shape) {
    const StTensor* t = f_.Find(name);
    if (t == nullptr) return Status::ParseError(src_ + ": missing tensor " + name);
    used_.insert(name);
    if (t->dtype != dtype) {
      return Status::ParseError(src_ + ": tensor " + name + ": expected dtype " + std::string(StDtypeName(dtype)) +
                                ", found " + std::string(StDtypeName(t->dtype)));
    }
    if (t->shape != shape) {
      return Status::ParseError(src_ + ": tensor " + name + ": expected shape " + Shape(shape) + ", found " +
                                Shape(t->shape));
    }
    return t;
  }
  bool Has(const std::string& name) const { return f_.Find(name) != nullptr; }
  Status CheckAllUsed() const {
    for (const StTensor& t : f_.tensors) {
      if (!used_.count(t.name)) return Status::ParseError(src_ + ": unexpected tensor " + t.name);
    }
    return Status::Ok();
  }

 private:
  const SafetensorsFile& f_;
  const std::string& src_;
  std::set<std::string> used_;
};

Status CheckWeightsMatch(const std::vector<ConvSpec>& specs, std::size_t n, auto conv_at) {
  if (n != specs.size()) {
    return Status::InvalidArgument("model: expected " + std::to_string(specs.size()) + " convs, found " +
                                   std::to_string(n));
  }
  for (std::size_t i = 0; i < n; ++i) {
    const auto& c = conv_at(i);
    const ConvSpec& s = specs[i];
    const std::size_t nw = static_cast<std::size_t>(s.cout) * s.k * s.k * s.cin;
    if (c.k != s.k || c.cin != s.cin || c.cout != s.cout || c.w.size() != nw ||
        c.bias.size() != static_cast<std::size_t>(s.cout)) {
      return Status::InvalidArgument("model: conv " + std::to_string(i) + " (" + ConvTensorPrefix(static_cast<int>(i)) +
                                     ") does not match the config: expected cout " + std::to_string(s.cout) + ", cin " +
                                     std::to_string(s.cin) + ", k " + std::to_string(s.k));
    }
  }
  return Status::Ok();
}

Status Finite(const std::string& src, const std::string& name, float v, bool positive) {
  if (!std::isfinite(v) || (positive && !(v > 0.0f))) {
    return Status::ParseError(src + ": tensor " + name + ": expected a " + (positive ? "positive " : "") +
                              "finite value, found " + FloatText(v));
  }
  return Status::Ok();
}

}  // namespace

std::vector<int> SalganLayerIndices() {
  // Every conv is followed by its activation (ReLU / sigmoid): two Sequential slots; a pool or upsample is one.
  std::vector<int> idx;
  int p = 0;
  for (const GraphOp& op : GraphOps()) {
    if (op.kind == GraphOp::kConv)
      idx.push_back(p), p += 2;
    else
      ++p;
  }
  return idx;
}

std::string ConvTensorPrefix(int conv) {
  static_assert(kNumConvs == 27);
  return "salgan." + std::to_string(SalganLayerIndices().at(static_cast<std::size_t>(conv)));
}

Result<ModelHeader> ReadModelHeader(const SafetensorsFile& file, const std::string& source) {
  auto field = [&](const char* key) -> Result<std::string> {
    const auto it = file.metadata.find(key);
    if (it == file.metadata.end()) return Status::ParseError(source + ": __metadata__." + key + ": missing");
    return it->second;
  };
  ModelHeader h;
  {
    ATTSLAM_ASSIGN_OR_RETURN(const std::string format, field("format"));
    if (format != kModelFormat) {
      return Status::Unsupported(source + ": __metadata__.format: expected \"" + kModelFormat + "\", found \"" +
                                 format + "\"");
    }
  }
  { ATTSLAM_ASSIGN_OR_RETURN(h.version, field("version")); }
  if (h.version != kModelVersion) {
    return Status::Unsupported(source + ": __metadata__.version: this build reads version " + kModelVersion +
                               ", found \"" + h.version + "\"");
  }
  { ATTSLAM_ASSIGN_OR_RETURN(h.precision, field("precision")); }
  if (h.precision != "f32" && h.precision != "int8") {
    return Status::Unsupported(source + ": __metadata__.precision: expected \"f32\" or \"int8\", found \"" +
                               h.precision + "\"");
  }
  auto parse = [&](const char* key, auto& out) -> Status {
    ATTSLAM_ASSIGN_OR_RETURN(const std::string v, field(key));
    const auto r = std::from_chars(v.data(), v.data() + v.size(), out);
    if (v.empty() || r.ec != std::errc() || r.ptr != v.data() + v.size()) {
      return Status::ParseError(source + ": __metadata__." + key + ": expected a number, found \"" + v + "\"");
    }
    return Status::Ok();
  };
  ATTSLAM_RETURN_IF_ERROR(parse("height", h.config.height));
  ATTSLAM_RETURN_IF_ERROR(parse("width", h.config.width));
  ATTSLAM_RETURN_IF_ERROR(parse("width_multiplier", h.config.width_multiplier));
  ATTSLAM_RETURN_IF_ERROR(parse("max_displacement", h.config.max_displacement));
  const Status valid = h.config.Validate();
  if (!valid.ok()) return Status::ParseError(source + ": __metadata__: " + valid.message());
  return h;
}

Result<SafetensorsFile> ModelToSafetensorsF32(const NetworkConfig& config, const NetworkWeights& weights) {
  ATTSLAM_RETURN_IF_ERROR(config.Validate());
  const auto specs = ConvSpecs(config);
  ATTSLAM_RETURN_IF_ERROR(CheckWeightsMatch(specs, weights.convs.size(),
                                            [&](std::size_t i) -> const ConvF32& { return weights.convs[i]; }));
  SafetensorsFile f;
  f.metadata = Metadata(config, "f32");
  for (int i = 0; i < kNumConvs; ++i) {
    const ConvF32& c = weights.convs[i];
    const std::string p = ConvTensorPrefix(i);
    const auto w = OhwiToOihw(c.w, c.cout, c.k, c.cin);
    f.tensors.push_back(MakeF32Tensor(p + ".weight", Oihw(specs[i]), w.data()));
    f.tensors.push_back(MakeF32Tensor(p + ".bias", {c.cout}, c.bias.data()));
  }
  f.tensors.push_back(MakeF32Tensor("alpha", {1}, &weights.alpha));
  return f;
}

Result<ModelF32> ModelF32FromSafetensors(const SafetensorsFile& file, const std::string& source) {
  ModelF32 m;
  {
    ATTSLAM_ASSIGN_OR_RETURN(const ModelHeader h, ReadModelHeader(file, source));
    if (h.precision != "f32") {
      return Status::Unsupported(source + ": __metadata__.precision: expected \"f32\", found \"" + h.precision +
                                 "\" (load it as an int8 model)");
    }
    m.config = h.config;
  }
  const auto specs = ConvSpecs(m.config);
  TensorReader r(file, source);
  for (int i = 0; i < kNumConvs; ++i) {
    const ConvSpec& s = specs[i];
    const std::string p = ConvTensorPrefix(i);
    ConvF32 c;
    c.k = s.k, c.cin = s.cin, c.cout = s.cout;
    {
      ATTSLAM_ASSIGN_OR_RETURN(const StTensor* w, r.Get(p + ".weight", StDtype::kF32, Oihw(s)));
      c.w = OihwToOhwi(TensorAsF32(*w), s.cout, s.k, s.cin);
    }
    {
      ATTSLAM_ASSIGN_OR_RETURN(const StTensor* b, r.Get(p + ".bias", StDtype::kF32, {s.cout}));
      c.bias = TensorAsF32(*b);
    }
    m.weights.convs.push_back(std::move(c));
  }
  {
    ATTSLAM_ASSIGN_OR_RETURN(const StTensor* a, r.Get("alpha", StDtype::kF32, {1}));
    m.weights.alpha = TensorAsF32(*a)[0];
  }
  ATTSLAM_RETURN_IF_ERROR(Finite(source, "alpha", m.weights.alpha, false));
  ATTSLAM_RETURN_IF_ERROR(r.CheckAllUsed());
  return m;
}

Result<SafetensorsFile> ModelToSafetensorsQ8(const NetworkConfig& config, const QuantizedWeights& weights,
                                             const ActivationRanges* ranges) {
  ATTSLAM_RETURN_IF_ERROR(config.Validate());
  const auto specs = ConvSpecs(config);
  ATTSLAM_RETURN_IF_ERROR(CheckWeightsMatch(specs, weights.convs.size(),
                                            [&](std::size_t i) -> const QConvWeights& { return weights.convs[i]; }));
  if (weights.acc_scale.size() != specs.size() || weights.out_scale.size() != specs.size()) {
    return Status::InvalidArgument("model: acc_scale and out_scale need one entry per conv");
  }
  SafetensorsFile f;
  f.metadata = Metadata(config, "int8");
  for (int i = 0; i < kNumConvs; ++i) {
    const QConvWeights& c = weights.convs[i];
    const std::string p = ConvTensorPrefix(i);
    const bool u8_out = i != kEmaConv && i != kNumConvs - 1;
    if (weights.acc_scale[i].size() != static_cast<std::size_t>(c.cout) ||
        c.requant.size() != (u8_out ? static_cast<std::size_t>(c.cout) : c.requant.size())) {
      return Status::InvalidArgument("model: conv " + std::to_string(i) + " (" + p +
                                     "): acc_scale / requant need one entry per output channel");
    }
    const auto w = OhwiToOihw(c.w, c.cout, c.k, c.cin);
    f.tensors.push_back(MakeI8Tensor(p + ".weight", Oihw(specs[i]), w.data()));
    f.tensors.push_back(MakeI32Tensor(p + ".bias", {c.cout}, c.bias.data()));
    f.tensors.push_back(MakeF32Tensor(p + ".acc_scale", {c.cout}, weights.acc_scale[i].data()));
    f.tensors.push_back(MakeF32Tensor(p + ".out_scale", {1}, &weights.out_scale[i]));
    if (u8_out) {
      std::vector<std::int32_t> mult(c.cout), shift(c.cout);
      for (int co = 0; co < c.cout; ++co) mult[co] = c.requant[co].multiplier, shift[co] = c.requant[co].shift;
      f.tensors.push_back(MakeI32Tensor(p + ".requant_multiplier", {c.cout}, mult.data()));
      f.tensors.push_back(MakeI32Tensor(p + ".requant_shift", {c.cout}, shift.data()));
    }
  }
  f.tensors.push_back(MakeF32Tensor("alpha", {1}, &weights.alpha));
  if (ranges != nullptr) {
    if (ranges->max_out.size() != static_cast<std::size_t>(kNumConvs)) {
      return Status::InvalidArgument("model: ActivationRanges.max_out needs " + std::to_string(kNumConvs) + " entries");
    }
    f.tensors.push_back(MakeF32Tensor("calibration.max_out", {kNumConvs}, ranges->max_out.data()));
    f.tensors.push_back(MakeF32Tensor("calibration.max_ema_pre", {1}, &ranges->max_ema_pre));
  }
  return f;
}

Result<ModelQ8> ModelQ8FromSafetensors(const SafetensorsFile& file, const std::string& source) {
  ModelQ8 m;
  {
    ATTSLAM_ASSIGN_OR_RETURN(const ModelHeader h, ReadModelHeader(file, source));
    if (h.precision != "int8") {
      return Status::Unsupported(source + ": __metadata__.precision: expected \"int8\", found \"" + h.precision +
                                 "\" (load it as an f32 model, or quantise it with `attslam model quantize`)");
    }
    m.config = h.config;
  }
  const auto specs = ConvSpecs(m.config);
  TensorReader r(file, source);
  QuantizedWeights& q = m.weights;
  for (int i = 0; i < kNumConvs; ++i) {
    const ConvSpec& s = specs[i];
    const std::string p = ConvTensorPrefix(i);
    const bool u8_out = i != kEmaConv && i != kNumConvs - 1;
    QConvWeights c;
    c.k = s.k, c.cin = s.cin, c.cout = s.cout;
    {
      ATTSLAM_ASSIGN_OR_RETURN(const StTensor* w, r.Get(p + ".weight", StDtype::kI8, Oihw(s)));
      c.w = OihwToOhwi(TensorAsI8(*w), s.cout, s.k, s.cin);
    }
    for (const std::int8_t v : c.w) {
      if (v == -128)
        return Status::ParseError(source + ": tensor " + p + ".weight: expected values in [-127, 127], found -128");
    }
    {
      ATTSLAM_ASSIGN_OR_RETURN(const StTensor* b, r.Get(p + ".bias", StDtype::kI32, {s.cout}));
      c.bias = TensorAsI32(*b);
    }
    std::vector<float> acc_scale;
    {
      ATTSLAM_ASSIGN_OR_RETURN(const StTensor* a, r.Get(p + ".acc_scale", StDtype::kF32, {s.cout}));
      acc_scale = TensorAsF32(*a);
    }
    for (const float v : acc_scale) ATTSLAM_RETURN_IF_ERROR(Finite(source, p + ".acc_scale", v, false));
    float out_scale = 0.0f;
    {
      ATTSLAM_ASSIGN_OR_RETURN(const StTensor* o, r.Get(p + ".out_scale", StDtype::kF32, {1}));
      out_scale = TensorAsF32(*o)[0];
    }
    ATTSLAM_RETURN_IF_ERROR(Finite(source, p + ".out_scale", out_scale, i != kNumConvs - 1));
    if (u8_out) {
      std::vector<std::int32_t> mult, shift;
      {
        ATTSLAM_ASSIGN_OR_RETURN(const StTensor* t, r.Get(p + ".requant_multiplier", StDtype::kI32, {s.cout}));
        mult = TensorAsI32(*t);
      }
      {
        ATTSLAM_ASSIGN_OR_RETURN(const StTensor* t, r.Get(p + ".requant_shift", StDtype::kI32, {s.cout}));
        shift = TensorAsI32(*t);
      }
      for (int co = 0; co < s.cout; ++co) {
        // (acc M + 2^(r-1)) >> r needs r in 1..62 and M >= 0 (qu8_conv.h).
        if (shift[co] < 1 || shift[co] > 62) {
          return Status::ParseError(source + ": tensor " + p + ".requant_shift[" + std::to_string(co) +
                                    "]: expected 1..62, found " + std::to_string(shift[co]));
        }
        if (mult[co] < 0) {
          return Status::ParseError(source + ": tensor " + p + ".requant_multiplier[" + std::to_string(co) +
                                    "]: expected >= 0, found " + std::to_string(mult[co]));
        }
        c.requant.push_back({mult[co], shift[co]});
      }
    }
    q.convs.push_back(std::move(c));
    q.acc_scale.push_back(std::move(acc_scale));
    q.out_scale.push_back(out_scale);
  }
  {
    ATTSLAM_ASSIGN_OR_RETURN(const StTensor* a, r.Get("alpha", StDtype::kF32, {1}));
    q.alpha = TensorAsF32(*a)[0];
  }
  ATTSLAM_RETURN_IF_ERROR(Finite(source, "alpha", q.alpha, false));
  if (r.Has("calibration.max_out") || r.Has("calibration.max_ema_pre")) {
    ActivationRanges ranges;
    {
      ATTSLAM_ASSIGN_OR_RETURN(const StTensor* t, r.Get("calibration.max_out", StDtype::kF32, {kNumConvs}));
      ranges.max_out = TensorAsF32(*t);
    }
    {
      ATTSLAM_ASSIGN_OR_RETURN(const StTensor* t, r.Get("calibration.max_ema_pre", StDtype::kF32, {1}));
      ranges.max_ema_pre = TensorAsF32(*t)[0];
    }
    m.ranges = std::move(ranges);
  }
  ATTSLAM_RETURN_IF_ERROR(r.CheckAllUsed());
  return m;
}

Status SaveModelF32(const std::string& path, const NetworkConfig& config, const NetworkWeights& weights) {
  Result<SafetensorsFile> f = ModelToSafetensorsF32(config, weights);
  if (!f.ok()) return f.status().WithContext(path);
  return WriteSafetensors(path, *f);
}

Status SaveModelQ8(const std::string& path, const NetworkConfig& config, const QuantizedWeights& weights,
                   const ActivationRanges* ranges) {
  Result<SafetensorsFile> f = ModelToSafetensorsQ8(config, weights, ranges);
  if (!f.ok()) return f.status().WithContext(path);
  return WriteSafetensors(path, *f);
}

Result<ModelF32> LoadModelF32(const std::string& path) {
  ATTSLAM_ASSIGN_OR_RETURN(const SafetensorsFile f, ReadSafetensors(path));
  return ModelF32FromSafetensors(f, path);
}

Result<ModelQ8> LoadModelQ8(const std::string& path) {
  ATTSLAM_ASSIGN_OR_RETURN(const SafetensorsFile f, ReadSafetensors(path));
  return ModelQ8FromSafetensors(f, path);
}

}  // namespace attslam::kernels::cnn
