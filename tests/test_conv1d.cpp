// model/conv1d: the oneDNN backend against libtorch's own convolution, forward and every gradient,
// and the decoder at batch 1 (where kAuto takes oneDNN) against the same rows in a batch of 2.
#include <gtest/gtest.h>

#include <ATen/Context.h>

#include "maskctl/core/error.hpp"
#include "maskctl/model/conv1d.hpp"
#include "maskctl/model/tokenizer.hpp"

namespace {
using maskctl::model::conv1d;
using maskctl::model::conv1d_backend_for;
using maskctl::model::ConvBackend;

torch::nn::Conv1d make_conv(int dilation, int stride = 1) {
  torch::manual_seed(dilation * 10 + stride);
  return torch::nn::Conv1d(torch::nn::Conv1dOptions(16, 24, 3).stride(stride).padding(dilation).dilation(dilation));
}

double max_rel(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).abs().max().item<double>() / std::max(1e-12, b.abs().max().item<double>());
}

TEST(Conv1d, MkldnnMatchesLibtorch) {
  if (!at::hasMKLDNN()) GTEST_SKIP() << "libtorch without oneDNN";
  for (int dilation : {1, 3, 9})
    for (int stride : {1, 2})
      for (int64_t batch : {1, 2})
        for (int64_t T : {49, 98}) {
          auto conv = make_conv(dilation, stride);
          const torch::Tensor x0 = torch::randn({batch, 16, T});
          const torch::Tensor up = torch::randn_like(conv(x0));  // a random upstream gradient
          auto run = [&](ConvBackend b) {
            conv->zero_grad();
            torch::Tensor x = x0.clone().requires_grad_(true);
            torch::Tensor y = conv1d(conv, x, b);
            (y * up).sum().backward();
            return std::vector<torch::Tensor>{y.detach(), x.grad(), conv->weight.grad().clone(), conv->bias.grad().clone()};
          };
          const auto ref = run(ConvBackend::kLibtorch), mk = run(ConvBackend::kMkldnn);
          const char* what[] = {"output", "input gradient", "weight gradient", "bias gradient"};
          for (size_t i = 0; i < ref.size(); ++i) {
            ASSERT_EQ(mk[i].sizes(), ref[i].sizes()) << what[i];
            EXPECT_LT(max_rel(mk[i], ref[i]), 1e-5) << what[i] << ", dilation " << dilation << ", stride " << stride << ", batch " << batch << ", T " << T;
          }
        }
}

TEST(Conv1d, AutoTakesMkldnnOnlyForBatchOneDilatedFloatOnOneCpuThread) {
  const int threads0 = torch::get_num_threads();
  torch::set_num_threads(1);
  auto dilated = make_conv(3), plain = make_conv(1);
  const torch::Tensor one = torch::randn({1, 16, 49}), two = torch::randn({2, 16, 49});
  const ConvBackend fast = at::hasMKLDNN() ? ConvBackend::kMkldnn : ConvBackend::kLibtorch;
  EXPECT_EQ(conv1d_backend_for(dilated, one), fast);
  EXPECT_EQ(conv1d_backend_for(dilated, two), ConvBackend::kLibtorch);  // libtorch already takes oneDNN above batch 1
  EXPECT_EQ(conv1d_backend_for(plain, one), ConvBackend::kLibtorch);    // native im2col is as fast undilated
  EXPECT_EQ(conv1d_backend_for(dilated, one.to(torch::kDouble)), ConvBackend::kLibtorch);
  // Asked for by name where it cannot run: a clear error, not a silent fallback.
  if (at::hasMKLDNN()) EXPECT_THROW(conv1d(dilated, one.to(torch::kDouble), ConvBackend::kMkldnn), maskctl::Error);
  torch::set_num_threads(2);
  EXPECT_EQ(conv1d_backend_for(dilated, one), ConvBackend::kLibtorch);  // measured on one thread only
  torch::set_num_threads(1);
  EXPECT_EQ(conv1d_backend_for(dilated, one), fast);
  const bool was = at::globalContext().userEnabledMkldnn();
  at::globalContext().setUserEnabledMkldnn(false);
  EXPECT_EQ(conv1d_backend_for(dilated, one), ConvBackend::kLibtorch);
  at::globalContext().setUserEnabledMkldnn(was);
  torch::set_num_threads(threads0);
}

TEST(Conv1d, DecoderAtBatchOneMatchesTheSameRowsInABatchOfTwo) {
  torch::manual_seed(3);
  maskctl::model::TokenizerConfig c;
  c.width = 32;
  c.code_dim = 16;
  c.codes = 8;
  c.quantizers = 2;
  maskctl::model::Tokenizer tok(c);
  tok->eval();
  torch::NoGradGuard ng;
  const int threads = torch::get_num_threads();
  torch::set_num_threads(1);  // where kAuto takes oneDNN at batch 1
  const torch::Tensor z = torch::randn({2, c.code_dim, 49});
  const torch::Tensor both = tok->decode_latent(z);
  for (int64_t b = 0; b < 2; ++b) EXPECT_LT(max_rel(tok->decode_latent(z.narrow(0, b, 1)), both.narrow(0, b, 1)), 1e-5) << "row " << b;
  torch::set_num_threads(threads);
}

}  // namespace
