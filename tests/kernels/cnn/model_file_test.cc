// safetensors container and SalNavNet model files: f32 and int8 round trips (bit-identical network outputs after
// reload), an independent reading of the bytes our writer produces, and every malformed-input error.
#include "kernels/cnn/model_file.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <string>

#include "tests/kernels/cnn/cnn_test_util.h"

namespace attslam::kernels::cnn {
namespace {

NetworkConfig Lite() {
  NetworkConfig c;
  c.height = 32, c.width = 48, c.width_multiplier = 0.125f, c.max_displacement = 1;
  return c;
}

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "attslam_model_file_" + name;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  std::string bytes(static_cast<std::size_t>(in.tellg()), '\0');
  in.seekg(0);
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return bytes;
}
void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// [N][header][data] from a header text and a data size (data bytes 0..size-1).
std::string Container(const std::string& header, std::size_t data_size) {
  std::string out(8, '\0');
  for (int b = 0; b < 8; ++b) out[b] = static_cast<char>((header.size() >> (8 * b)) & 0xff);
  out += header;
  for (std::size_t i = 0; i < data_size; ++i) out += static_cast<char>(i);
  return out;
}

void ExpectError(const Status& s, std::initializer_list<std::string> needles) {
  ASSERT_FALSE(s.ok());
  for (const std::string& n : needles) EXPECT_NE(s.message().find(n), std::string::npos) << s.ToString();
}

TEST(ModelFile, SalganIndicesFollowSalEmaSequential) {
  const std::vector<int> expect = {0,  2,  5,  7,  10, 12, 14, 17, 19, 21, 24, 26, 28, 30,
                                   32, 34, 37, 39, 41, 44, 46, 48, 51, 53, 56, 58, 60};
  EXPECT_EQ(SalganLayerIndices(), expect);
  EXPECT_EQ(ConvTensorPrefix(kEmaConv), "salgan.30");  // SalEMA's default ema_loc
}

TEST(Safetensors, RoundTripsTensorsAndMetadata) {
  SafetensorsFile f;
  const float a[6] = {1.5f, -2.0f, 0.0f, 3.25f, 1e-30f, -7.0f};
  const std::int8_t b[3] = {-127, 0, 127};
  const std::int32_t c[2] = {-2147483647, 65536};
  f.tensors.push_back(MakeI8Tensor("b", {3}, b));
  f.tensors.push_back(MakeF32Tensor("a.weight", {2, 3}, a));
  f.tensors.push_back(MakeI32Tensor("c", {2}, c));
  f.tensors.push_back(MakeF32Tensor("scalar", {}, a + 3));
  f.tensors.push_back(MakeF32Tensor("empty", {0, 4}, a));
  f.metadata = {{"k", "v \"quoted\"\n\\"}, {"unicode", "\xc3\xa9"}};
  const auto bytes = SerializeSafetensors(f);
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  const auto g = ParseSafetensors(*bytes, "mem");
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  EXPECT_EQ(g->metadata, f.metadata);
  ASSERT_EQ(g->tensors.size(), 5u);
  for (const StTensor& t : f.tensors) {
    const StTensor* u = g->Find(t.name);
    ASSERT_NE(u, nullptr) << t.name;
    EXPECT_EQ(u->dtype, t.dtype);
    EXPECT_EQ(u->shape, t.shape);
    EXPECT_EQ(u->data, t.data);
  }
  EXPECT_EQ(TensorAsF32(*g->Find("a.weight"))[3], 3.25f);
  EXPECT_EQ(TensorAsI32(*g->Find("c"))[0], -2147483647);
  EXPECT_EQ(TensorAsF32(*g->Find("scalar")), std::vector<float>{3.25f});
}

TEST(Safetensors, RejectsMalformedContainers) {
  const std::string ok_tensor = R"("t":{"dtype":"F32","shape":[2],"data_offsets":[0,8]})";
  ASSERT_TRUE(ParseSafetensors(Container("{" + ok_tensor + "}", 8), "bad.st").ok());
  ExpectError(ParseSafetensors("abc", "bad.st").status(), {"bad.st", "truncated"});
  {
    std::string s = Container("{" + ok_tensor + "}", 8);
    s[0] = static_cast<char>(200);  // header length 200 + ... > file
    ExpectError(ParseSafetensors(s, "bad.st").status(), {"bad.st", "header length", "past the end"});
  }
  ExpectError(ParseSafetensors(Container(R"({"t":{"dtype":"F32",)", 8), "bad.st").status(),
              {"bad.st", "bad JSON header"});
  ExpectError(
      ParseSafetensors(Container(R"({"t":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}} x)", 8), "bad.st").status(),
      {"bad.st", "bad JSON header", "expected end of input"});  // trailing characters
  ExpectError(
      ParseSafetensors(Container(R"({"t":{"dtype":"F32","shape":[2],"data_offsets":[0,16]}})", 8), "bad.st").status(),
      {"bad.st", "tensor t", "run past the data buffer"});
  ExpectError(
      ParseSafetensors(Container(R"({"t":{"dtype":"F32","shape":[3],"data_offsets":[0,8]}})", 8), "bad.st").status(),
      {"bad.st", "tensor t", "needs 12 bytes"});
  ExpectError(
      ParseSafetensors(Container(R"({"t":{"dtype":"Q4","shape":[2],"data_offsets":[0,8]}})", 8), "bad.st").status(),
      {"bad.st", "tensor t", "unknown dtype Q4"});
  ExpectError(
      ParseSafetensors(Container(R"({"t":{"dtype":"F32","shape":[-2],"data_offsets":[0,8]}})", 8), "bad.st").status(),
      {"bad.st", "tensor t", "shape"});
  ExpectError(ParseSafetensors(Container(R"({"t":{"dtype":"F32","shape":[2]}})", 8), "bad.st").status(),
              {"bad.st", "tensor t", "missing field \"data_offsets\""});
  ExpectError(ParseSafetensors(Container("{" + ok_tensor + "," + ok_tensor + "}", 8), "bad.st").status(),
              {"bad.st", "duplicate tensor \"t\""});
  ExpectError(ParseSafetensors(Container(R"({"t":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                                         R"("u":{"dtype":"I8","shape":[4],"data_offsets":[4,8]}})",
                                         8),
                               "bad.st")
                  .status(),
              {"bad.st", "overlap"});
  ExpectError(
      ParseSafetensors(Container(R"({"t":{"dtype":"F32","shape":[2],"data_offsets":[4,12]}})", 12), "bad.st").status(),
      {"bad.st", "tensor t", "belong to no tensor"});
  ExpectError(ParseSafetensors(Container("{" + ok_tensor + "}", 10), "bad.st").status(),
              {"bad.st", "cover 8 bytes", "has 10"});
  ExpectError(ParseSafetensors(Container(R"({"__metadata__":{"k":1}})", 0), "bad.st").status(),
              {"bad.st", "__metadata__.k"});
  // Found by tests/fuzz/safetensors_fuzzer: the reader took an empty name, which SerializeSafetensors refuses, so
  // the file could not be written back.
  ExpectError(
      ParseSafetensors(Container(R"({"":{"dtype":"U8","shape":[0],"data_offsets":[0,0]}})", 0), "bad.st").status(),
      {"bad.st: tensor \"\": expected a non-empty tensor name"});
  SafetensorsFile unnamed;
  unnamed.tensors = {MakeI8Tensor("", {0}, nullptr)};
  ExpectError(SerializeSafetensors(unnamed).status(), {"invalid tensor name \"\""});
  // A product of dims that overflows 64 bits is a size mismatch, not a wrap-around.
  ExpectError(ParseSafetensors(Container(R"({"t":{"dtype":"F32","shape":[4294967296,4294967296],)"
                                         R"("data_offsets":[0,0]}})",
                                         0),
                               "bad.st")
                  .status(),
              {"bad.st", "tensor t", "needs more bytes"});
  SafetensorsFile dup;
  const float v = 1.0f;
  dup.tensors = {MakeF32Tensor("x", {1}, &v), MakeF32Tensor("x", {1}, &v)};
  ExpectError(SerializeSafetensors(dup).status(), {"duplicate tensor x"});
}

// The exact bytes of a small file, worked out by hand from the layout in safetensors.h: the header is compact JSON
// with the metadata first, each tensor's fields in the order dtype, shape, data_offsets, then spaces up to a
// multiple of 8; the data is laid out by decreasing element size, ties in the given order: a (F32), c (I32), b (I8).
TEST(Safetensors, WritesTheExactHeaderBytes) {
  SafetensorsFile f;
  const float a[2] = {1.0f, -2.0f};
  const std::int8_t b[3] = {1, 2, 3};
  const std::int32_t c[1] = {7};
  f.tensors = {MakeI8Tensor("b", {3}, b), MakeF32Tensor("a", {2}, a), MakeI32Tensor("c", {}, c)};
  f.metadata = {{"version", "1"}, {"format", "x \"q\""}};
  const std::string bytes = SerializeSafetensors(f).value();
  const std::string json = R"({"__metadata__":{"format":"x \"q\"","version":"1"},)"
                           R"("b":{"dtype":"I8","shape":[3],"data_offsets":[12,15]},)"
                           R"("a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                           R"("c":{"dtype":"I32","shape":[],"data_offsets":[8,12]}})";
  const std::string header = json + std::string((8 - json.size() % 8) % 8, ' ');
  ASSERT_EQ(bytes.size(), 8 + header.size() + 15);
  EXPECT_EQ(bytes.substr(0, 8), Container(header, 0).substr(0, 8));  // the little-endian length
  EXPECT_EQ(bytes.substr(8, header.size()), header);
  std::int32_t c_back = 0;
  float a_back[2] = {};
  std::memcpy(a_back, bytes.data() + 8 + header.size(), 8);
  std::memcpy(&c_back, bytes.data() + 8 + header.size() + 8, 4);
  EXPECT_EQ(c_back, 7);
  EXPECT_EQ(a_back[1], -2.0f);
  EXPECT_EQ(bytes.substr(8 + header.size() + 12), std::string("\x01\x02\x03"));

  // A name that is not UTF-8 cannot be written as JSON text.
  SafetensorsFile latin1;
  latin1.tensors = {MakeF32Tensor("caf\xe9", {1}, a)};
  ExpectError(SerializeSafetensors(latin1).status(), {"UTF-8"});
}

// What a JSON DOM would accept silently, the reader rejects, naming the tensor or key.
TEST(Safetensors, RejectsDuplicateKeysNonCountsAndDeepNesting) {
  const std::string t = R"("t":{"dtype":"F32","shape":[2],"data_offsets":[0,8]})";
  ExpectError(ParseSafetensors(Container(R"({"t":{"dtype":"F32","dtype":"F32","shape":[2],"data_offsets":[0,8]}})", 8),
                               "bad.st")
                  .status(),
              {"bad.st", "tensor t: duplicate field \"dtype\""});
  ExpectError(ParseSafetensors(Container(R"({"__metadata__":{"k":"a","k":"b"},)" + t + "}", 8), "bad.st").status(),
              {"bad.st", "__metadata__: duplicate key \"k\""});
  ExpectError(
      ParseSafetensors(Container(R"({"t":{"dtype":"F32","shape":[2],"data_offsets":[0,8],"x":1}})", 8), "bad.st")
          .status(),
      {"bad.st", "tensor t: unknown field \"x\""});
  // Counts are non-negative integers written as such: not -0, 2.0, 2e0, or past int64.
  for (const char* dim : {"-0", "2.0", "2e0", "\"2\"", "9223372036854775808"}) {
    ExpectError(ParseSafetensors(
                    Container(std::string(R"({"t":{"dtype":"F32","shape":[)") + dim + R"(],"data_offsets":[0,8]}})", 8),
                    "bad.st")
                    .status(),
                {"bad.st", "tensor t: shape: expected non-negative integers"});
  }
  ExpectError(
      ParseSafetensors(Container(R"({"t":{"dtype":"F32","shape":[2],"data_offsets":[0,8.0]}})", 8), "bad.st").status(),
      {"bad.st", "tensor t: data_offsets"});
  // 33 nested arrays: past the limit of 32, refused before anything recursive sees them.
  const std::string deep =
      R"({"t":{"dtype":"F32","shape":)" + std::string(33, '[') + std::string(33, ']') + R"(,"data_offsets":[0,8]}})";
  ExpectError(ParseSafetensors(Container(deep, 8), "bad.st").status(), {"bad.st", "nested deeper than 32"});
  const std::string ok =
      R"({"t":{"dtype":"F32","shape":)" + std::string(30, '[') + std::string(30, ']') + R"(,"data_offsets":[0,8]}})";
  ExpectError(ParseSafetensors(Container(ok, 8), "bad.st").status(), {"bad.st", "shape: expected non-negative"});
  // Not UTF-8 inside a string.
  ExpectError(ParseSafetensors(Container("{\"caf\xe9\":{}}", 0), "bad.st").status(), {"bad.st", "bad JSON header"});
}

// Deterministic byte flips and truncations of a valid file: every outcome is a parse or an error naming the file
// (run under ASan/UBSan this also checks the parser never reads out of bounds).
TEST(Safetensors, SurvivesCorruptedBytes) {
  SafetensorsFile f;
  const float a[4] = {1.0f, 2.0f, 3.0f, 4.0f};
  const std::int8_t b[3] = {1, 2, 3};
  f.tensors = {MakeF32Tensor("a", {2, 2}, a), MakeI8Tensor("b", {3}, b)};
  f.metadata = {{"format", "x"}};
  const std::string good = SerializeSafetensors(f).value();
  std::uint32_t state = 12345;
  auto next = [&] { return state = state * 1664525u + 1013904223u; };
  int parsed = 0, rejected = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string s = good;
    if (trial % 3 == 0) {
      s.resize(next() % s.size());
    } else {
      for (int k = 0; k < 1 + trial % 4; ++k) s[next() % s.size()] = static_cast<char>(next() >> 24);
    }
    const auto r = ParseSafetensors(s, "fuzz.st");
    if (r.ok()) {
      ++parsed;
    } else {
      ++rejected;
      ASSERT_EQ(r.status().message().rfind("fuzz.st: ", 0), 0u) << r.status().ToString();
    }
  }
  EXPECT_GT(rejected, 1000);
  EXPECT_GT(parsed, 0);  // flips inside the tensor bytes leave a valid file
}

// Reads what our writer wrote without our reader: header length, JSON text search, raw floats at the offsets.
TEST(ModelFile, F32FileReadsIndependently) {
  const NetworkConfig c = Lite();
  const NetworkWeights w = RandomNetworkWeights(c, 5);
  const std::string path = TempPath("indep.safetensors");
  ASSERT_TRUE(SaveModelF32(path, c, w).ok());
  const std::string bytes = ReadBytes(path);
  ASSERT_GE(bytes.size(), 8u);
  std::uint64_t n = 0;
  for (int b = 0; b < 8; ++b) n |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[b])) << (8 * b);
  EXPECT_EQ(n % 8, 0u);
  const std::string header = bytes.substr(8, n);
  EXPECT_EQ(header.front(), '{');
  EXPECT_NE(header.find(R"("format":"attslam-salnavnet")"), std::string::npos) << header;
  EXPECT_NE(header.find(R"("version":"1")"), std::string::npos);
  EXPECT_NE(header.find(R"("precision":"f32")"), std::string::npos);
  EXPECT_NE(header.find(R"("height":"32")"), std::string::npos);
  EXPECT_NE(header.find(R"("width_multiplier":"0.125")"), std::string::npos);
  // salgan.5.weight is conv 2: OIHW [cout, cin, 3, 3].
  const ConvF32& conv = w.convs[2];
  const std::string key = "\"salgan.5.weight\":{";
  const std::size_t at = header.find(key);
  ASSERT_NE(at, std::string::npos);
  const std::string entry = header.substr(at, header.find('}', at) - at);
  EXPECT_NE(entry.find("\"dtype\":\"F32\""), std::string::npos) << entry;
  const std::string shape = "\"shape\":[" + std::to_string(conv.cout) + "," + std::to_string(conv.cin) + ",3,3]";
  EXPECT_NE(entry.find(shape), std::string::npos) << entry;
  const std::size_t off = entry.find("\"data_offsets\":[");
  ASSERT_NE(off, std::string::npos);
  const std::size_t begin = std::stoull(entry.substr(off + 16));
  const std::size_t end = std::stoull(entry.substr(entry.find(',', off + 16) + 1));
  EXPECT_EQ(end - begin, conv.w.size() * 4);
  EXPECT_EQ(begin % 4, 0u);
  const char* data = bytes.data() + 8 + n + begin;
  for (int o = 0; o < conv.cout; o += 3) {
    for (int ci = 0; ci < conv.cin; ++ci) {
      float v;
      std::memcpy(&v, data + 4 * (((static_cast<std::size_t>(o) * conv.cin + ci) * 3 + 2) * 3 + 1), 4);
      EXPECT_EQ(v, conv.weight(o, 2, 1, ci)) << o << " " << ci;
    }
  }
}

TEST(ModelFile, F32RoundTripIsBitIdentical) {
  const NetworkConfig c = Lite();
  const NetworkWeights w = RandomNetworkWeights(c, 21);
  const std::string path = TempPath("f32.safetensors");
  ASSERT_TRUE(SaveModelF32(path, c, w).ok());
  const auto m = LoadModelF32(path);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->config.height, c.height);
  EXPECT_EQ(m->config.width, c.width);
  EXPECT_EQ(m->config.width_multiplier, c.width_multiplier);
  EXPECT_EQ(m->config.max_displacement, c.max_displacement);
  EXPECT_EQ(m->weights.alpha, w.alpha);
  for (int i = 0; i < kNumConvs; ++i) {
    EXPECT_EQ(m->weights.convs[i].w, w.convs[i].w) << i;
    EXPECT_EQ(m->weights.convs[i].bias, w.convs[i].bias) << i;
  }
  NetworkF32 a(c, w), b(m->config, m->weights);
  for (int t = 0; t < 2; ++t) {
    const auto img = testing::SmoothFrame(c.height, c.width, t);
    const std::vector<float> ya = a.Forward(img.data()).v;
    EXPECT_EQ(ya, b.Forward(img.data()).v) << "frame " << t;
  }
}

TEST(ModelFile, Q8RoundTripIsBitIdentical) {
  const NetworkConfig c = Lite();
  const NetworkWeights w = RandomNetworkWeights(c, 22);
  NetworkF32 f32(c, w);
  ActivationRanges ranges;
  for (int t = 0; t < 2; ++t) f32.Forward(testing::SmoothFrame(c.height, c.width, 2 * t, 4).data(), &ranges);
  const auto q = QuantizeNetwork(c, w, ranges);
  ASSERT_TRUE(q.ok()) << q.status().ToString();
  const std::string path = TempPath("q8.safetensors");
  ASSERT_TRUE(SaveModelQ8(path, c, *q, &ranges).ok());
  const auto m = LoadModelQ8(path);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ASSERT_TRUE(m->ranges.has_value());
  EXPECT_EQ(m->ranges->max_out, ranges.max_out);
  EXPECT_EQ(m->ranges->max_ema_pre, ranges.max_ema_pre);
  EXPECT_EQ(m->weights.acc_scale, q->acc_scale);
  EXPECT_EQ(m->weights.out_scale, q->out_scale);
  for (int i = 0; i < kNumConvs; ++i) {
    EXPECT_EQ(m->weights.convs[i].w, q->convs[i].w) << i;
    EXPECT_EQ(m->weights.convs[i].bias, q->convs[i].bias) << i;
    ASSERT_EQ(m->weights.convs[i].requant.size(), q->convs[i].requant.size()) << i;
    for (std::size_t j = 0; j < q->convs[i].requant.size(); ++j) {
      EXPECT_EQ(m->weights.convs[i].requant[j].multiplier, q->convs[i].requant[j].multiplier);
      EXPECT_EQ(m->weights.convs[i].requant[j].shift, q->convs[i].requant[j].shift);
    }
  }
  NetworkQ8 a(c, *q, QVariant::kScalar), b(m->config, m->weights, QVariant::kScalar);
  for (int t = 0; t < 3; ++t) {
    const auto img = testing::SmoothFrame(c.height, c.width, t);
    const std::vector<float> ya = a.Forward(img.data()).v;
    EXPECT_EQ(ya, b.Forward(img.data()).v) << "frame " << t;
  }
  // Without ranges the file loads with none.
  ASSERT_TRUE(SaveModelQ8(path, c, *q).ok());
  const auto m2 = LoadModelQ8(path);
  ASSERT_TRUE(m2.ok()) << m2.status().ToString();
  EXPECT_FALSE(m2->ranges.has_value());
}

TEST(ModelFile, RejectsBadModels) {
  const NetworkConfig c = Lite();
  const NetworkWeights w = RandomNetworkWeights(c, 3);
  const auto good = ModelToSafetensorsF32(c, w);
  ASSERT_TRUE(good.ok());
  ASSERT_TRUE(ModelF32FromSafetensors(*good, "m.st").ok());
  auto with = [&](auto edit) {
    SafetensorsFile f = *good;
    edit(f);
    return ModelF32FromSafetensors(f, "m.st").status();
  };
  auto find = [](SafetensorsFile& f, const std::string& name) -> StTensor& {
    for (StTensor& t : f.tensors)
      if (t.name == name) return t;
    ADD_FAILURE() << name;
    return f.tensors[0];
  };
  ExpectError(with([&](SafetensorsFile& f) { find(f, "salgan.7.bias").name = "salgan.7.biass"; }),
              {"m.st", "missing tensor salgan.7.bias"});
  ExpectError(with([&](SafetensorsFile& f) { f.tensors.push_back(MakeF32Tensor("extra", {1}, &w.alpha)); }),
              {"m.st", "unexpected tensor extra"});
  ExpectError(with([&](SafetensorsFile& f) {
                find(f, "salgan.60.weight").shape = {1, 8, 1, 1, 1};
              }),
              {"m.st", "tensor salgan.60.weight", "expected shape [1, 8, 1, 1]"});
  ExpectError(with([&](SafetensorsFile& f) { find(f, "alpha").dtype = StDtype::kI32; }),
              {"m.st", "tensor alpha", "expected dtype F32, found I32"});
  ExpectError(with([&](SafetensorsFile& f) { f.metadata["format"] = "onnx"; }), {"m.st", "__metadata__.format"});
  ExpectError(with([&](SafetensorsFile& f) { f.metadata["version"] = "2"; }), {"m.st", "__metadata__.version"});
  ExpectError(with([&](SafetensorsFile& f) { f.metadata.erase("width"); }), {"m.st", "__metadata__.width", "missing"});
  ExpectError(with([&](SafetensorsFile& f) { f.metadata["height"] = "12x"; }), {"m.st", "__metadata__.height"});
  ExpectError(with([&](SafetensorsFile& f) { f.metadata["height"] = "40"; }), {"m.st", "NetworkConfig.height"});
  EXPECT_EQ(with([&](SafetensorsFile& f) { f.metadata["version"] = "2"; }).code(), StatusCode::kUnsupported);

  // Files: truncated, absent, and the other precision.
  const std::string path = TempPath("bad.safetensors");
  ASSERT_TRUE(SaveModelF32(path, c, w).ok());
  const std::string bytes = ReadBytes(path);
  WriteBytes(path, bytes.substr(0, bytes.size() - 100));
  ExpectError(LoadModelF32(path).status(), {path, "truncated"});
  WriteBytes(path, bytes.substr(0, 6));
  ExpectError(LoadModelF32(path).status(), {path, "truncated"});
  ExpectError(LoadModelF32(TempPath("absent.safetensors")).status(), {"absent.safetensors"});
  WriteBytes(path, bytes);
  ExpectError(LoadModelQ8(path).status(), {path, "__metadata__.precision", "expected \"int8\""});

  // int8: a requant shift that would make the kernel shift by a negative amount.
  ActivationRanges r;
  for (float& m : r.max_out) m = 2.0f;
  const auto q = QuantizeNetwork(c, w, r);
  ASSERT_TRUE(q.ok());
  auto qf = ModelToSafetensorsQ8(c, *q, nullptr);
  ASSERT_TRUE(qf.ok());
  ASSERT_TRUE(ModelQ8FromSafetensors(*qf, "q.st").ok());
  StTensor& shift = find(*qf, "salgan.2.requant_shift");
  std::vector<std::int32_t> sv = TensorAsI32(shift);
  sv[1] = 0;
  shift = MakeI32Tensor(shift.name, shift.shape, sv.data());
  ExpectError(ModelQ8FromSafetensors(*qf, "q.st").status(), {"q.st", "salgan.2.requant_shift[1]", "1..62"});
}

}  // namespace
}  // namespace attslam::kernels::cnn
