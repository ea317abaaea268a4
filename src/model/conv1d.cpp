#include "maskctl/model/conv1d.hpp"

#include <ATen/Context.h>

#include "maskctl/core/error.hpp"

namespace maskctl::model {

namespace {
int64_t only(const torch::ExpandingArray<1>& a) { return a->at(0); }
// The padding where it is explicit and zero (what at::mkldnn_convolution takes), else null.
const torch::ExpandingArray<1>* explicit_zero_padding(const torch::nn::detail::ConvNdOptions<1>& o) {
  if (c10::get_if<torch::enumtype::kZeros>(&o.padding_mode()) == nullptr) return nullptr;
  return c10::get_if<torch::ExpandingArray<1>>(&o.padding());
}
}  // namespace

ConvBackend conv1d_backend_for(const torch::nn::Conv1d& conv, const torch::Tensor& x) {
  const auto& o = conv->options;
  const bool mkldnn = at::hasMKLDNN() && at::globalContext().userEnabledMkldnn();
  // One intra-op thread: where control runs its passes, and where the gain was measured.
  return mkldnn && at::get_num_threads() == 1 && x.is_cpu() && x.scalar_type() == torch::kFloat && x.dim() == 3 && x.size(0) == 1 &&
                 only(o.dilation()) > 1 && o.groups() == 1 && explicit_zero_padding(o)
             ? ConvBackend::kMkldnn
             : ConvBackend::kLibtorch;
}

torch::Tensor conv1d(torch::nn::Conv1d& conv, const torch::Tensor& x, ConvBackend backend) {
  if (backend == ConvBackend::kAuto) backend = conv1d_backend_for(conv, x);
  if (backend == ConvBackend::kLibtorch) return conv(x);
  if (!at::hasMKLDNN()) throw Error("conv1d: this libtorch has no oneDNN (mkldnn) backend");
  if (!x.is_cpu() || x.scalar_type() != torch::kFloat || x.dim() != 3) throw Error("conv1d: the mkldnn backend takes CPU float [B, C, T]");
  const auto& o = conv->options;
  const auto* pad = explicit_zero_padding(o);
  if (!pad) throw Error("conv1d: the mkldnn backend takes explicit zero padding");
  // As a 2-D convolution over [B, C, 1, T] with [out, in, 1, k] kernels.
  return at::mkldnn_convolution(x.unsqueeze(2), conv->weight.unsqueeze(2), conv->bias, {0, only(*pad)}, {1, only(o.stride())},
                                {1, only(o.dilation())}, o.groups())
      .squeeze(2);
}

}  // namespace maskctl::model
