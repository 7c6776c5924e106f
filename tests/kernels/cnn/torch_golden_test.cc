// The C++ fp32 SalNavNet against PyTorch. quantized_models/tools/make_golden.py builds a random-weight checkpoint
// in SalEMA's format (legacy pickle, "module." prefix, learned alpha), exports it with export_salema.py's code and
// records what torch computes over a 5-frame 48x64 clip: the saliency maps, lambda, beta and the EMA state.
//
// The committed copy lives in tests/kernels/cnn/golden/ (made with Debian 12's python3-torch 1.13). Where torch is
// installed, torch_golden_live.sh regenerates it into the build folder and runs this test on the fresh files
// (ATTSLAM_CNN_GOLDEN_DIR points there), so the comparison is against the torch on this machine as well.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "kernels/cnn/model_file.h"
#include "kernels/cnn/safetensors.h"
#include "kernels/cnn/salnavnet.h"

namespace attslam::kernels::cnn {
namespace {

std::string GoldenDir() {
  const char* env = std::getenv("ATTSLAM_CNN_GOLDEN_DIR");
  return env != nullptr && *env != '\0' ? std::string(env) : std::string(ATTSLAM_CNN_GOLDEN_DIR);
}

struct Golden {
  int frames = 0, h = 0, w = 0;
  std::vector<std::uint8_t> bgr;  // frames x h x w x 3
  std::vector<float> saliency;    // frames x h x w
  std::vector<float> lambda, beta;
  std::vector<float> ema_state;  // frames x (h/16) x (w/16) x C
  std::int64_t state_size = 0;   // per frame
};

Golden LoadGolden(const std::string& dir) {
  auto file = ReadSafetensors(dir + "/golden.safetensors");
  EXPECT_TRUE(file.ok()) << file.status().message();
  Golden g;
  if (!file.ok()) return g;
  const StTensor* frames = file->Find("frames");
  const StTensor* sal = file->Find("saliency");
  const StTensor* lam = file->Find("lambda");
  const StTensor* beta = file->Find("beta");
  const StTensor* state = file->Find("ema_state");
  EXPECT_TRUE(frames && sal && lam && beta && state) << "golden.safetensors lacks a tensor";
  if (!(frames && sal && lam && beta && state)) return g;
  EXPECT_EQ(frames->dtype, StDtype::kU8);
  EXPECT_EQ(frames->shape.size(), 4u);
  g.frames = static_cast<int>(frames->shape[0]);
  g.h = static_cast<int>(frames->shape[1]);
  g.w = static_cast<int>(frames->shape[2]);
  g.bgr = frames->data;
  g.saliency = TensorAsF32(*sal);
  g.lambda = TensorAsF32(*lam);
  g.beta = TensorAsF32(*beta);
  g.ema_state = TensorAsF32(*state);
  g.state_size = state->NumElements() / g.frames;
  return g;
}

TEST(TorchGolden, Fp32NetworkMatchesTorchOverAFiveFrameClip) {
  const std::string dir = GoldenDir();
  auto model = LoadModelF32(dir + "/model_f32.safetensors");
  ASSERT_TRUE(model.ok()) << model.status().message();
  const Golden g = LoadGolden(dir);
  ASSERT_EQ(g.frames, 5);
  ASSERT_EQ(model->config.height, g.h);
  ASSERT_EQ(model->config.width, g.w);
  EXPECT_FLOAT_EQ(model->config.width_multiplier, 0.125f);

  NetworkF32 net(model->config, model->weights);
  const std::size_t frame_bytes = static_cast<std::size_t>(g.h) * g.w * 3;
  const std::size_t map_size = static_cast<std::size_t>(g.h) * g.w;
  for (int t = 0; t < g.frames; ++t) {
    const TensorF32& out = net.Forward(g.bgr.data() + t * frame_bytes);
    ASSERT_EQ(out.v.size(), map_size);
    float max_abs = 0.0f, range_lo = 1.0f, range_hi = 0.0f;
    for (std::size_t i = 0; i < map_size; ++i) {
      const float ref = g.saliency[t * map_size + i];
      max_abs = std::max(max_abs, std::fabs(out.v[i] - ref));
      range_lo = std::min(range_lo, ref), range_hi = std::max(range_hi, ref);
    }
    EXPECT_LE(max_abs, 1e-4f) << "frame " << t;
    // A map that is constant would make the comparison empty: the random net must produce structure.
    EXPECT_GT(range_hi - range_lo, 0.01f) << "frame " << t;
    EXPECT_NEAR(net.last_lambda(), g.lambda[t], 1e-5f) << "frame " << t;
    EXPECT_NEAR(net.last_beta(), g.beta[t], 1e-5f) << "frame " << t;

    const TensorF32& state = net.ema_state();
    ASSERT_EQ(static_cast<std::int64_t>(state.v.size()), g.state_size);
    float state_max = 0.0f, state_err = 0.0f;
    for (std::int64_t i = 0; i < g.state_size; ++i) {
      const float ref = g.ema_state[t * g.state_size + i];
      state_max = std::max(state_max, std::fabs(ref));
      state_err = std::max(state_err, std::fabs(state.v[i] - ref));
    }
    EXPECT_LE(state_err, 1e-5f * std::max(1.0f, state_max)) << "frame " << t;
    std::printf("frame %d: lambda %.6f  max |C++ - torch| saliency %.2e, EMA state %.2e (of max %.3g)\n", t,
                static_cast<double>(net.last_lambda()), static_cast<double>(max_abs), static_cast<double>(state_err),
                static_cast<double>(state_max));
  }
  // The clip: first frame (no history), a slow pan, a repeated frame, a cut.
  EXPECT_EQ(g.lambda[0], 0.0f);
  EXPECT_EQ(g.beta[0], 1.0f);
  EXPECT_NEAR(g.lambda[3], 1.0f, 1e-6f);
  EXPECT_LT(g.lambda[4], g.lambda[2]);
}

TEST(TorchGolden, TorchFollowsTheDocumentedEmaEquations) {
  // beta_t = 1 - lambda_t (1 - sigmoid(alpha)) and S_t = beta_t x_t + (1 - beta_t) S_{t-1}, with x_t the EMA
  // conv's pre-activation: recomputed here from torch's lambda and states and a fresh network per frame (Reset:
  // lambda = 0, so its state is x_t itself).
  const std::string dir = GoldenDir();
  auto model = LoadModelF32(dir + "/model_f32.safetensors");
  ASSERT_TRUE(model.ok()) << model.status().message();
  const Golden g = LoadGolden(dir);
  ASSERT_EQ(g.frames, 5);
  const float s = 1.0f / (1.0f + std::exp(-model->weights.alpha));
  NetworkF32 fresh(model->config, model->weights);
  const std::size_t frame_bytes = static_cast<std::size_t>(g.h) * g.w * 3;
  for (int t = 0; t < g.frames; ++t) {
    EXPECT_NEAR(g.beta[t], 1.0f - g.lambda[t] * (1.0f - s), 1e-6f) << "frame " << t;
    fresh.Reset();
    fresh.Forward(g.bgr.data() + t * frame_bytes);
    const std::vector<float>& x = fresh.ema_state().v;
    float err = 0.0f, scale = 1.0f;
    for (std::int64_t i = 0; i < g.state_size; ++i) {
      const float prev = t == 0 ? 0.0f : g.ema_state[(t - 1) * g.state_size + i];
      const float expect = g.beta[t] * x[i] + (1.0f - g.beta[t]) * prev;
      err = std::max(err, std::fabs(g.ema_state[t * g.state_size + i] - expect));
      scale = std::max(scale, std::fabs(expect));
    }
    EXPECT_LE(err, 1e-5f * scale) << "frame " << t;
  }
}

}  // namespace
}  // namespace attslam::kernels::cnn
