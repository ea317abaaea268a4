// Issue 4's latency targets: unconstrained 196-frame generation on 2 cores (<= 150 ms), and the
// tokenizer decoder forward and forward+backward at batch 1 and 32 (the control optimiser runs
// it hundreds of times per motion). Uses models/default when present (MASKCTL_MODEL overrides),
// otherwise untrained models of the same default configuration: latency does not depend on the
// weights, only on the shapes.
#include <benchmark/benchmark.h>

#include "maskctl/control/des.hpp"

#include <ATen/Context.h>

#include <cstdlib>
#include <filesystem>

#include "maskctl/control/rigid_bones.hpp"
#include "maskctl/features/recover.hpp"
#include "maskctl/goals/physical.hpp"
#include "maskctl/model/conv1d.hpp"
#include "maskctl/model/generator.hpp"
#include "maskctl/model/runtime.hpp"

using namespace maskctl::model;

namespace {

std::filesystem::path model_dir() {
  const char* e = std::getenv("MASKCTL_MODEL");
  return e ? std::filesystem::path(e) : std::filesystem::path(MASKCTL_SOURCE_DIR) / "models/default";
}

Generator& generator() {
  static Generator g = [] {
    if (std::filesystem::exists(model_dir() / "t2m.ckpt")) return Generator::load(model_dir());
    Generator u;
    TokenizerConfig tc;
    u.tokenizer.model = Tokenizer(tc);
    u.tokenizer.norm = Normaliser::from_vectors(std::vector<float>(263, 0.f), std::vector<float>(263, 1.f));
    TransformerConfig mc;
    mc.codes = tc.codes;
    mc.quantizers = tc.quantizers;
    u.masked.vocab = Vocabulary({"a", "person", "walks", "forward"});
    mc.vocab = u.masked.vocab.size();
    u.masked.model = MaskTransformer(mc);
    u.residual.model = ResidualTransformer(mc);
    u.tokenizer.model->eval();
    u.masked.model->eval();
    u.residual.model->eval();
    return u;
  }();
  return g;
}

void set_threads(benchmark::State& st) { configure_runtime(int(st.range(0))); }

// range(0) threads, range(1) prompts per call, range(2) 1 = let a one-prompt call cap itself
// at one thread, 0 = run on all threads (the default).
void BM_Generate196(benchmark::State& st) {
  set_threads(st);
  auto& g = generator();
  GenerateOptions opt;
  opt.single_thread_max_batch = st.range(2) ? 1 : 0;
  std::vector<GenerateRequest> req(size_t(st.range(1)), {"a person walks forward", 196});
  for (auto _ : st) {
    opt.seed++;
    auto out = g.generate(req, opt);
    benchmark::DoNotOptimize(out[0].joints.xyz.data());
  }
  st.SetLabel(std::filesystem::exists(model_dir() / "t2m.ckpt") ? "trained weights" : "untrained weights, same shapes");
}
BENCHMARK(BM_Generate196)
    ->ArgNames({"threads", "prompts", "cap"})
    ->Args({1, 1, 1})->Args({2, 1, 1})->Args({2, 1, 0})->Args({1, 16, 1})->Args({2, 16, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// Decoder: codes' embeddings [B, D, 49] -> features [B, 196, 263] -> joints (the control path).
void BM_Decoder(benchmark::State& st) {
  configure_runtime(2);
  const int64_t b = st.range(0);
  const bool backward = st.range(1) != 0;
  auto& tok = generator().tokenizer;
  torch::Tensor z0 = torch::randn({b, tok.model->config().code_dim, 49});
  for (auto _ : st) {
    if (backward) {
      torch::Tensor z = z0.clone().requires_grad_(true);
      torch::Tensor j = maskctl::features::recover_joints(tok.norm.denormalise(tok.model->decode_latent(z)));
      j.square().mean().backward();
      benchmark::DoNotOptimize(z.grad().data_ptr<float>());
    } else {
      torch::NoGradGuard ng;
      torch::Tensor j = maskctl::features::recover_joints(tok.norm.denormalise(tok.model->decode_latent(z0)));
      benchmark::DoNotOptimize(j.data_ptr<float>());
    }
  }
}
BENCHMARK(BM_Decoder)->ArgNames({"batch", "backward"})->Args({1, 0})->Args({1, 1})->Args({32, 0})->Args({32, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// One control pass split in its parts, at batch 1 with the weights frozen as controlled
// generation freezes them (no weight gradients): range(0) 0 = the decoder's convolutions alone,
// 1 = + denormalise and R (recover_joints), 2 = control::decode_joints (what control runs: only the
// 67 channels R reads decoded, then R); range(1) 1 = forward and backward; range(2) threads.
void BM_ControlPassParts(benchmark::State& st) {
  configure_runtime(int(st.range(2)));
  const bool with_recover = st.range(0) != 0, backward = st.range(1) != 0;
  auto& tok = generator().tokenizer;
  for (auto& p : tok.model->parameters()) p.set_requires_grad(false);
  torch::Tensor z0 = torch::randn({1, tok.model->config().code_dim, 49});
  auto run = [&](const torch::Tensor& z) {
    if (st.range(0) == 2) return maskctl::control::decode_joints(tok, z.transpose(1, 2));
    torch::Tensor f = tok.model->decode_latent(z);
    return with_recover ? maskctl::features::recover_joints(tok.norm.denormalise(f)) : f;
  };
  for (auto _ : st) {
    if (backward) {
      torch::Tensor z = z0.clone().requires_grad_(true);
      run(z).square().mean().backward();
      benchmark::DoNotOptimize(z.grad().data_ptr<float>());
    } else {
      torch::NoGradGuard ng;
      benchmark::DoNotOptimize(run(z0).data_ptr<float>());
    }
  }
  for (auto& p : tok.model->parameters()) p.set_requires_grad(true);
}
BENCHMARK(BM_ControlPassParts)->ArgNames({"recover", "backward", "threads"})
    ->Args({0, 0, 1})->Args({0, 1, 1})->Args({1, 0, 1})->Args({1, 1, 1})->Args({2, 0, 1})->Args({2, 1, 1})->Args({1, 1, 2})
    ->Args({2, 1, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// The decoder's dilated kernel at batch 1 (a control pass's shape) on each conv1d backend:
// range(0) 0 = libtorch (its native im2col path at this size), 1 = oneDNN; range(1) frames.
void BM_DilatedConv(benchmark::State& st) {
  configure_runtime(1);
  const auto backend = st.range(0) ? maskctl::model::ConvBackend::kMkldnn : maskctl::model::ConvBackend::kLibtorch;
  if (backend == maskctl::model::ConvBackend::kMkldnn && !at::hasMKLDNN()) {
    st.SkipWithError("libtorch without oneDNN");
    return;
  }
  torch::manual_seed(1);
  torch::nn::Conv1d conv(torch::nn::Conv1dOptions(128, 128, 3).padding(9).dilation(9));
  for (auto& p : conv->parameters()) p.set_requires_grad(false);
  const torch::Tensor x0 = torch::randn({1, 128, st.range(1)});
  for (auto _ : st) {
    torch::Tensor x = x0.clone().requires_grad_(true);
    maskctl::model::conv1d(conv, x, backend).square().sum().backward();
    benchmark::DoNotOptimize(x.grad().data_ptr<float>());
  }
  st.SetLabel(st.range(0) ? "mkldnn" : "libtorch");
}
BENCHMARK(BM_DilatedConv)->ArgNames({"mkldnn", "frames"})->Args({0, 49})->Args({1, 49})->Args({0, 98})->Args({1, 98})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// The fused kernels against the libtorch graphs they replace: R, the re-boning to fixed lengths
// and self-penetration on one 196-frame motion, forward and backward, as every control pass runs them.
// range(0) 0 = fused, 1 = libtorch.
torch::Tensor motion_like_joints() {
  torch::manual_seed(1);
  return torch::cumsum(0.01 * torch::randn({1, 196, 22, 3}), 1) + 0.3 * torch::randn({1, 1, 22, 3});
}

void BM_RigidBones(benchmark::State& st) {
  configure_runtime(1);
  const auto backend = st.range(0) ? maskctl::control::RigidBonesBackend::kLibtorch : maskctl::control::RigidBonesBackend::kFused;
  const torch::Tensor j0 = motion_like_joints(), L = maskctl::control::median_bone_lengths(j0);
  for (auto _ : st) {
    torch::Tensor j = j0.clone().requires_grad_(true);
    maskctl::control::with_bone_lengths(j, L, backend).square().sum().backward();
    benchmark::DoNotOptimize(j.grad().data_ptr<float>());
  }
  st.SetLabel(st.range(0) ? "libtorch" : "fused");
}
BENCHMARK(BM_RigidBones)->ArgNames({"libtorch"})->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SelfPenetration(benchmark::State& st) {
  namespace ph = maskctl::goals::physical;
  configure_runtime(1);
  const auto backend = st.range(0) ? ph::SelfPenetrationBackend::kLibtorch : ph::SelfPenetrationBackend::kFused;
  const torch::Tensor j0 = motion_like_joints();
  for (auto _ : st) {
    torch::Tensor j = j0.clone().requires_grad_(true);
    torch::relu(ph::self_penetration(j, 0.0, backend)).sum().backward();
    benchmark::DoNotOptimize(j.grad().data_ptr<float>());
  }
  st.SetLabel(st.range(0) ? "libtorch" : "fused");
}
BENCHMARK(BM_SelfPenetration)->ArgNames({"libtorch"})->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Recover(benchmark::State& st) {
  configure_runtime(1);
  const auto backend = st.range(0) ? maskctl::features::RecoverBackend::kLibtorch : maskctl::features::RecoverBackend::kFused;
  torch::manual_seed(1);
  const torch::Tensor f0 = 0.3 * torch::randn({1, 196, 263});
  for (auto _ : st) {
    torch::Tensor f = f0.clone().requires_grad_(true);
    maskctl::features::recover_joints(f, backend).square().sum().backward();
    benchmark::DoNotOptimize(f.grad().data_ptr<float>());
  }
  st.SetLabel(st.range(0) ? "libtorch" : "fused");
}
BENCHMARK(BM_Recover)->ArgNames({"libtorch"})->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
