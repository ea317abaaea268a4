#pragma once
// A 1-D convolution with a choice of backend. libtorch 1.13 runs a batch-1 CPU convolution of
// fewer than 20,480 input values (128 channels x 160 frames) on its native im2col path, which
// for dilated kernels is 1.4-1.5x slower than oneDNN (mkldnn) on the same tensors (BM_DilatedConv,
// one thread, forward and backward); the
// decoder's dilated residual blocks run at 49 and 98 frames, and control runs the decoder at
// batch 1 hundreds of times a sample (bench/results/model.md, BM_ControlPassParts). Every
// backend computes the same function and its gradients (test Conv1d.MkldnnMatchesLibtorch).
#include <torch/torch.h>

namespace maskctl::model {

enum class ConvBackend {
  kAuto,      // kMkldnn where it is the faster one (conv1d_backend_for), else kLibtorch
  kLibtorch,  // the module's own forward (libtorch picks its path)
  kMkldnn,    // at::mkldnn_convolution (CPU float only; needs libtorch built with oneDNN)
};

// What kAuto runs for `x` [B, C, T] through `conv`: oneDNN for a batch-1 dilated CPU float
// convolution on one intra-op thread where libtorch has it and mkldnn is enabled, else libtorch.
ConvBackend conv1d_backend_for(const torch::nn::Conv1d& conv, const torch::Tensor& x);

torch::Tensor conv1d(torch::nn::Conv1d& conv, const torch::Tensor& x, ConvBackend backend = ConvBackend::kAuto);

}  // namespace maskctl::model
